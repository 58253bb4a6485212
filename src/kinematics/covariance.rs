//! The joint covariance Σ: a validated symmetric positive definite matrix.

use nalgebra::SMatrix;

use super::{Joints, clamped_sqrt};

/// Why a matrix is not a usable joint covariance.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CovarianceError {
    /// The entries given do not make an `N × N` matrix.
    #[error("a joint covariance for {joints} joints needs {expected} entries, got {got}")]
    WrongSize {
        /// The number of joints.
        joints: usize,
        /// Entries needed.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// An entry is NaN or infinite.
    #[error("entry ({row}, {column}) of the joint covariance is {value}: entries must be finite")]
    NotFinite {
        /// Row, from 0.
        row: usize,
        /// Column, from 0.
        column: usize,
        /// The entry.
        value: f64,
    },
    /// `Σ[i][j] ≠ Σ[j][i]`.
    #[error(
        "the joint covariance is not symmetric: entry ({row}, {column}) is {upper} but \
         ({column}, {row}) is {lower}"
    )]
    NotSymmetric {
        /// Row of the upper entry.
        row: usize,
        /// Column of the upper entry.
        column: usize,
        /// `Σ[row][column]`.
        upper: f64,
        /// `Σ[column][row]`.
        lower: f64,
    },
    /// Some direction has zero or negative variance.
    #[error(
        "the joint covariance is not positive definite (smallest eigenvalue {smallest_eigenvalue:e}); \
         every joint needs a positive variance and no combination of joints may have none"
    )]
    NotPositiveDefinite {
        /// The smallest eigenvalue found.
        smallest_eigenvalue: f64,
    },
}

/// A joint covariance Σ: an `N × N` symmetric positive definite matrix, with its inverse and
/// smallest eigenvalue computed once.
///
/// The paper's planner reads it as the uncertainty a joint motion accrues: a joint step `δq`
/// costs `sqrt(δqᵀ Σ δq)`.
///
/// # Example
///
/// ```
/// use covplan::kinematics::Covariance;
///
/// let sigma = Covariance::from_std_devs([1.0, 0.5, 0.25])?;
/// assert_eq!(sigma.matrix()[(1, 1)], 0.25);
/// assert!(Covariance::<2>::from_row_slice(&[1.0, 2.0, 2.0, 1.0]).is_err()); // indefinite
/// # Ok::<(), covplan::kinematics::CovarianceError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Covariance<const N: usize> {
    matrix: SMatrix<f64, N, N>,
    inverse: SMatrix<f64, N, N>,
    smallest_eigenvalue: f64,
    /// The diagonal when Σ is diagonal: norms then take `N` products instead of `N²`.
    diagonal: Option<Joints<N>>,
    /// The lower Cholesky factor `L`, `Σ = L Lᵀ`.
    factor: SMatrix<f64, N, N>,
}

impl<const N: usize> Covariance<N> {
    /// Σ from a matrix.
    ///
    /// # Errors
    ///
    /// [`CovarianceError`] when an entry is not finite, the matrix is not symmetric (to a relative
    /// 1e-12), or it is not positive definite.
    pub fn new(matrix: SMatrix<f64, N, N>) -> Result<Self, CovarianceError> {
        let scale = matrix.amax();
        for row in 0..N {
            for column in 0..N {
                let value = matrix[(row, column)];
                if !value.is_finite() {
                    return Err(CovarianceError::NotFinite { row, column, value });
                }
                let lower = matrix[(column, row)];
                if column > row && (value - lower).abs() > 1e-12 * scale {
                    return Err(CovarianceError::NotSymmetric {
                        row,
                        column,
                        upper: value,
                        lower,
                    });
                }
            }
        }
        let matrix = (matrix + matrix.transpose()) * 0.5;
        // Dynamic storage: nalgebra's eigen-solver does not take a generic `N` (built once).
        let smallest_eigenvalue = nalgebra::DMatrix::from_iterator(N, N, matrix.iter().copied())
            .symmetric_eigenvalues()
            .min();
        let not_definite = CovarianceError::NotPositiveDefinite {
            smallest_eigenvalue,
        };
        // Cholesky decides definiteness; the eigenvalue only reports how far off it is.
        let cholesky = matrix.cholesky().ok_or(not_definite)?;
        if smallest_eigenvalue.is_nan() || smallest_eigenvalue <= 0.0 {
            return Err(not_definite);
        }
        let is_diagonal = (0..N).all(|i| (0..N).all(|j| i == j || matrix[(i, j)] == 0.0));
        Ok(Self {
            matrix,
            inverse: cholesky.inverse(),
            smallest_eigenvalue,
            diagonal: is_diagonal.then(|| matrix.diagonal()),
            factor: cholesky.l(),
        })
    }

    /// Σ from its entries, row by row (`N²` of them).
    ///
    /// # Errors
    ///
    /// [`CovarianceError::WrongSize`] for a slice of the wrong length, else as [`new`](Self::new).
    pub fn from_row_slice(entries: &[f64]) -> Result<Self, CovarianceError> {
        if entries.len() != N * N {
            return Err(CovarianceError::WrongSize {
                joints: N,
                expected: N * N,
                got: entries.len(),
            });
        }
        Self::new(SMatrix::from_row_slice(entries))
    }

    /// The diagonal Σ = diag(variances).
    ///
    /// # Errors
    ///
    /// As [`new`](Self::new): a variance that is not finite and positive.
    pub fn diagonal(variances: [f64; N]) -> Result<Self, CovarianceError> {
        Self::new(SMatrix::from_diagonal(&Joints::from(variances)))
    }

    /// The diagonal `Σ = diag(σ₁², …, σ_N²)` of independent joints with these standard deviations.
    ///
    /// # Errors
    ///
    /// As [`new`](Self::new): a deviation that is zero or not finite.
    pub fn from_std_devs(std_devs: [f64; N]) -> Result<Self, CovarianceError> {
        Self::diagonal(std_devs.map(|s| s * s))
    }

    /// Σ.
    pub fn matrix(&self) -> &SMatrix<f64, N, N> {
        &self.matrix
    }

    /// Σ⁻¹.
    pub fn inverse(&self) -> &SMatrix<f64, N, N> {
        &self.inverse
    }

    /// The lower Cholesky factor `L` of `Σ = L Lᵀ`: `L z` with `z ~ N(0, I)` is a sample of
    /// `N(0, Σ)`.
    pub fn cholesky(&self) -> &SMatrix<f64, N, N> {
        &self.factor
    }

    /// The smallest eigenvalue `λ_min(Σ)`.
    pub fn smallest_eigenvalue(&self) -> f64 {
        self.smallest_eigenvalue
    }

    /// Whether Σ is diagonal (independent joints).
    pub fn is_diagonal(&self) -> bool {
        self.diagonal.is_some()
    }

    /// The variances when Σ is diagonal.
    pub(crate) fn variances(&self) -> Option<&Joints<N>> {
        self.diagonal.as_ref()
    }

    /// `vᵀ Σ v`.
    #[expect(clippy::inline_always, reason = "a call cost a fifth of a cached edge")]
    #[inline(always)]
    pub fn norm_squared(&self, v: &Joints<N>) -> f64 {
        match &self.diagonal {
            Some(diagonal) => (0..N).map(|i| diagonal[i] * v[i] * v[i]).sum(),
            None => (v.transpose() * self.matrix * v)[(0, 0)],
        }
    }

    /// `sqrt(vᵀ Σ v)`, the Σ-length of a joint motion `v`.
    #[inline]
    pub fn norm(&self, v: &Joints<N>) -> f64 {
        clamped_sqrt(self.norm_squared(v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_what_is_not_a_covariance() {
        assert!(matches!(
            Covariance::<2>::from_row_slice(&[1.0, 0.0, 0.0]),
            Err(CovarianceError::WrongSize {
                expected: 4,
                got: 3,
                ..
            })
        ));
        assert!(matches!(
            Covariance::<2>::from_row_slice(&[1.0, 0.5, 0.4, 1.0]),
            Err(CovarianceError::NotSymmetric {
                row: 0,
                column: 1,
                ..
            })
        ));
        assert!(matches!(
            Covariance::diagonal([1.0, f64::NAN]),
            Err(CovarianceError::NotFinite {
                row: 1,
                column: 1,
                ..
            })
        ));
        assert!(matches!(
            Covariance::diagonal([1.0, 0.0]),
            Err(CovarianceError::NotPositiveDefinite { .. })
        ));
        let error = Covariance::<2>::from_row_slice(&[1.0, 2.0, 2.0, 1.0]).unwrap_err();
        assert!(
            matches!(error, CovarianceError::NotPositiveDefinite { smallest_eigenvalue } if (smallest_eigenvalue + 1.0).abs() < 1e-12)
        );
    }

    #[test]
    fn inverse_and_norm() {
        let sigma = Covariance::<3>::from_row_slice(&[2.0, 0.5, 0.0, 0.5, 1.0, 0.1, 0.0, 0.1, 0.5])
            .unwrap();
        let identity = sigma.matrix() * sigma.inverse();
        assert!((identity - SMatrix::<f64, 3, 3>::identity()).amax() < 1e-14);
        let v = Joints::from([1.0, -1.0, 2.0]);
        assert!((sigma.norm_squared(&v) - (2.0 + 1.0 + 2.0 - 1.0 - 0.4 + 0.0)).abs() < 1e-14);
        assert!(!sigma.is_diagonal());
        assert!(Covariance::from_std_devs([1.0, 0.5]).unwrap().is_diagonal());
    }
}
