//! The papers' benches as parameter sets, with their sources, loadable from and savable to
//! TOML (unknown fields rejected), so users can describe their own hardware.

pub mod abry16;
pub mod zheng16;

pub use abry16::{Abry16Bench, Abry16Plant, TableSource};
pub use zheng16::{Zheng16Bench, Zheng16Controller};

use std::fmt;
use std::path::{Path, PathBuf};

/// An error reading or writing a bench file.
#[derive(Debug)]
#[non_exhaustive]
pub enum BenchFileError {
    /// The file could not be read or written.
    Io {
        /// File.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The TOML is malformed or does not match the bench (an unknown field, a wrong type).
    Parse {
        /// File.
        path: PathBuf,
        /// Line (1-based), when known.
        line: Option<usize>,
        /// What is wrong, naming the field.
        message: String,
    },
    /// The bench parses but a parameter is invalid.
    Invalid {
        /// File.
        path: PathBuf,
        /// The parameter error.
        source: pneu_core::ParamError,
    },
}

impl fmt::Display for BenchFileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BenchFileError::Io { path, source } => write!(f, "{}: {source}", path.display()),
            BenchFileError::Parse { path, line: Some(l), message } => write!(f, "{}:{l}: {message}", path.display()),
            BenchFileError::Parse { path, line: None, message } => write!(f, "{}: {message}", path.display()),
            BenchFileError::Invalid { path, source } => write!(f, "{}: invalid parameter: {source}", path.display()),
        }
    }
}

impl std::error::Error for BenchFileError {}

/// Parses a bench from TOML text; `path` only labels errors.
pub fn from_toml<B: serde::de::DeserializeOwned>(text: &str, path: &Path) -> Result<B, BenchFileError> {
    toml::from_str::<B>(text).map_err(|e| {
        let line = e.span().map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
        BenchFileError::Parse { path: path.to_path_buf(), line, message: e.message().to_string() }
    })
}

/// Serialises a bench to TOML.
pub fn to_toml<B: serde::Serialize>(bench: &B) -> String {
    toml::to_string_pretty(bench).unwrap_or_else(|e| format!("# serialisation failed: {e}\n"))
}

/// Reads a bench file.
pub fn load<B: serde::de::DeserializeOwned>(path: &Path) -> Result<B, BenchFileError> {
    let text =
        std::fs::read_to_string(path).map_err(|source| BenchFileError::Io { path: path.to_path_buf(), source })?;
    from_toml(&text, path)
}
