//! What is wrong with a scenario file, and where.

/// Where in a scenario file something is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// The file (or the origin given to [`Problem::from_toml`](super::Problem::from_toml)).
    pub file: String,
    /// The line, from 1, when known.
    pub line: Option<usize>,
    /// The key, dotted with array indices: `obstacles[2].circle.radius`.
    pub key: String,
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{line}", self.file)?,
            None => write!(f, "{}", self.file)?,
        }
        if !self.key.is_empty() {
            write!(f, ": `{}`", self.key)?;
        }
        Ok(())
    }
}

/// What is wrong with a scenario file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file cannot be read.
    #[error("{file}: cannot read it: {source}")]
    Read {
        /// The file.
        file: String,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not valid TOML.
    #[error("{file}:{line}:{column}: {}not valid TOML: {message}", key.as_ref().map(|k| format!("`{k}`: ")).unwrap_or_default())]
    Syntax {
        /// The file.
        file: String,
        /// The line, from 1.
        line: usize,
        /// The column, from 1.
        column: usize,
        /// The key being written on that line, with its table (`goal.phi`), when it has one.
        key: Option<String>,
        /// The parser's message.
        message: String,
    },
    /// A key that is unknown, missing, of the wrong type, or a value that is not allowed.
    #[error("{at}: {message}")]
    Invalid {
        /// Where.
        at: Location,
        /// What is wrong and what to write instead.
        message: String,
    },
    /// The file is larger than any scenario needs ([`MAX_FILE_BYTES`](super::MAX_FILE_BYTES)).
    #[error(
        "{file}: more than the {limit} bytes a scenario file may have: a scenario is an arm, a \
         lattice, a query and obstacles, a few kilobytes"
    )]
    TooLarge {
        /// The file.
        file: String,
        /// The largest size read, bytes.
        limit: u64,
    },
    /// A number outside its allowed range.
    #[error("{at} = {value} is out of range: {allowed}")]
    OutOfRange {
        /// Where.
        at: Location,
        /// The value given.
        value: String,
        /// The allowed range.
        allowed: String,
    },
}
