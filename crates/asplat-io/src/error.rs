//! The IO error type: always names the file and what is wrong with it.
use std::path::{Path, PathBuf};
use thiserror::Error;

/// An error reading or writing a file.
#[derive(Debug, Error)]
pub enum IoError {
    /// The operating system refused (missing file, permissions, full disk).
    #[error("{}: {source}", path.display())]
    Os {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The file's content is malformed.
    #[error("{}: {msg}", path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the line or element where known.
        msg: String,
    },
}

impl IoError {
    /// A format error for `path`.
    pub fn format(path: &Path, msg: impl Into<String>) -> Self {
        IoError::Format {
            path: path.to_path_buf(),
            msg: msg.into(),
        }
    }

    /// An OS error for `path`; an unexpected end of file reads as truncation.
    pub fn os(path: &Path, source: std::io::Error) -> Self {
        if source.kind() == std::io::ErrorKind::UnexpectedEof {
            return Self::format(
                path,
                "file is truncated (ends before the data the header declares)",
            );
        }
        IoError::Os {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, IoError>;
