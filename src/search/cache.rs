//! Edge costs computed once and remembered.

use std::hash::Hash;

use rustc_hash::FxHashMap;

use super::{Metric, MetricStats};

/// A [`Metric`] wrapper that computes each edge's true cost at most once and answers repeats
/// from a hash map, counting computations and hits in its [`MetricStats`].
///
/// Worth it when an edge costs more than a hash lookup (tens of nanoseconds): costs that solve
/// for points inside the edge or check the edge for obstacles, or searches that ask for
/// the same edge many times (re-openings, repeated queries, lazy search). An edge is keyed by
/// `(from, to, edge)`, so parallel edges keep their own costs.
///
/// A [route-dependent](Metric::route_dependent) metric is never cached: its costs change with the
/// route, so every call goes through to it (and counts as a computation).
///
/// # Example
///
/// ```
/// use covplan::search::{EdgeCache, Metric};
///
/// struct Slow(u32);
/// impl Metric<u32, ()> for Slow {
///     fn cost(&mut self, from: &u32, to: &u32, _: ()) -> Option<f64> {
///         self.0 += 1;
///         Some(f64::from(from.abs_diff(*to)))
///     }
/// }
/// let mut cached = EdgeCache::new(Slow(0));
/// assert_eq!(cached.cost(&1, &4, ()), Some(3.0));
/// assert_eq!(cached.cost(&1, &4, ()), Some(3.0));
/// assert_eq!(cached.inner().0, 1);
/// assert_eq!(cached.stats().edge_cache_hits, 1);
/// ```
#[derive(Debug)]
pub struct EdgeCache<S, E, M> {
    inner: M,
    costs: FxHashMap<(S, S, E), Option<f64>>,
    computations: u64,
    hits: u64,
}

impl<S, E, M> EdgeCache<S, E, M> {
    /// Caches the costs of `inner`.
    pub fn new(inner: M) -> Self {
        Self {
            inner,
            costs: FxHashMap::default(),
            computations: 0,
            hits: 0,
        }
    }

    /// The wrapped metric.
    pub fn inner(&self) -> &M {
        &self.inner
    }

    /// The number of edges whose cost is remembered.
    pub fn len(&self) -> usize {
        self.costs.len()
    }

    /// Whether no cost is remembered yet.
    pub fn is_empty(&self) -> bool {
        self.costs.is_empty()
    }

    /// The remembered edges and their costs (`None`: not traversable), in no particular order.
    pub fn iter(&self) -> impl Iterator<Item = (&(S, S, E), Option<f64>)> {
        self.costs.iter().map(|(edge, cost)| (edge, *cost))
    }
}

impl<S, E, M> Metric<S, E> for EdgeCache<S, E, M>
where
    S: Clone + Eq + Hash,
    E: Copy + Eq + Hash,
    M: Metric<S, E>,
{
    fn cost(&mut self, from: &S, to: &S, edge: E) -> Option<f64> {
        if self.inner.route_dependent() {
            self.computations += 1;
            return self.inner.cost(from, to, edge);
        }
        let key = (from.clone(), to.clone(), edge);
        if let Some(&cost) = self.costs.get(&key) {
            self.hits += 1;
            return cost;
        }
        self.computations += 1;
        let cost = self.inner.cost(from, to, edge);
        self.costs.insert(key, cost);
        cost
    }

    fn estimate(&self, from: &S, to: &S, edge: E) -> f64 {
        self.inner.estimate(from, to, edge)
    }

    fn min_cost(&self) -> f64 {
        self.inner.min_cost()
    }

    fn route_dependent(&self) -> bool {
        self.inner.route_dependent()
    }

    fn settle(&mut self, state: &S, parent: Option<&S>) {
        self.inner.settle(state, parent);
    }

    fn stats(&self) -> MetricStats {
        MetricStats {
            edge_computations: self.computations,
            edge_cache_hits: self.hits,
            ..self.inner.stats()
        }
    }
}
