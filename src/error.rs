//! The application's error type.

/// Everything that can go wrong in the `smpc` application.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Invalid input from the formulation crate (names the field).
    #[error(transparent)]
    Formulation(#[from] smpc_formulations::Error),
    /// A field of a scenario or a command-line value cannot be used.
    #[error("invalid `{field}`: {problem}")]
    Invalid {
        /// Dotted path of the field.
        field: String,
        /// What is wrong.
        problem: String,
    },
    /// A JSON document could not be parsed (serde names the field and position).
    #[error("{context}: {source}")]
    Json {
        /// What was being read.
        context: String,
        /// The parser's message.
        source: serde_json::Error,
    },
    /// A file could not be read or written.
    #[error("{context}: {source}")]
    Io {
        /// What was being done.
        context: String,
        /// The system's error.
        source: std::io::Error,
    },
    /// A figure could not be drawn.
    #[error("plotting {figure}: {problem}")]
    Plot {
        /// Which file.
        figure: String,
        /// What went wrong.
        problem: String,
    },
}

impl Error {
    /// Shorthand for [`Error::Invalid`].
    pub fn invalid(field: impl Into<String>, problem: impl Into<String>) -> Self {
        Error::Invalid {
            field: field.into(),
            problem: problem.into(),
        }
    }
    /// Wraps an I/O error with context.
    pub fn io(context: impl Into<String>, source: std::io::Error) -> Self {
        Error::Io {
            context: context.into(),
            source,
        }
    }
    /// Wraps a JSON error with context.
    pub fn json(context: impl Into<String>, source: serde_json::Error) -> Self {
        Error::Json {
            context: context.into(),
            source,
        }
    }
}

/// The application's result type.
pub type Result<T> = std::result::Result<T, Error>;
