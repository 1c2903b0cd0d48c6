//! The crate's errors: writing a bag ([`BagError`]) and reading one ([`ReadError`]). They live
//! apart from the writer and the reader so that the files, metadata and directory helpers
//! both use can name them without depending on either.

use thiserror::Error;

/// Errors writing a bag; each names the path or topic.
#[derive(Debug, Error)]
pub enum BagError {
    /// File-system failure (unwritable path, full disk, file size limit).
    #[error("bag {path}: {message}")]
    Io { path: String, message: String },
    /// MCAP encoding failure.
    #[error("bag {path}: MCAP: {message}")]
    Mcap { path: String, message: String },
    /// A message that cannot be serialised, or an unknown topic.
    #[error("bag topic {topic}: {message}")]
    Message { topic: String, message: String },
}

/// A bag that cannot be read at all, naming the path.
#[derive(Debug, Error)]
pub enum ReadError {
    /// File-system failure or no bag at the path.
    #[error("bag {path}: {message}")]
    Io {
        /// Path.
        path: String,
        /// What failed.
        message: String,
    },
    /// metadata.yaml is unreadable.
    #[error("bag {path}: metadata.yaml: {message}")]
    Metadata {
        /// Path of metadata.yaml.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// Nothing readable in the bag (empty, or not MCAP).
    #[error("bag {path}: no readable messages ({detail})")]
    Empty {
        /// Bag path.
        path: String,
        /// Why (warnings collected while reading).
        detail: String,
    },
}
