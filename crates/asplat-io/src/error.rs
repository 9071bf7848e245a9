//! The IO error type: always names the file and what is wrong with it.
use std::path::{Path, PathBuf};
use thiserror::Error;

/// An error reading or writing a file.
#[derive(Debug, Error)]
pub enum IoError {
    /// The operating system refused (missing file, permissions, full disk).
    #[error("{}: {}", path.display(), plain(cause))]
    Os {
        /// The file.
        path: PathBuf,
        /// The OS error (not a `source`: its text is the message itself,
        /// and a chained source printed it twice).
        cause: std::io::Error,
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

/// An OS error's text without its code ("No such file or directory", not
/// "... (os error 2)").
fn plain(e: &std::io::Error) -> String {
    let t = e.to_string();
    match t.find(" (os error ") {
        Some(i) => t[..i].to_string(),
        None => t,
    }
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
            cause: source,
        }
    }
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, IoError>;
