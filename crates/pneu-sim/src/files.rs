//! The text files benches and scenarios are written in: reading a file with its name in the
//! error, TOML parsing with the line of the error, and writing TOML. A room below the bench,
//! the scenario and the catalogue, which all read and write these files.

use std::path::Path;

use serde::Serialize;

use crate::error::SimError;

/// Reads a text file, naming it in the error.
pub(crate) fn read_text(path: &Path) -> Result<String, SimError> {
    std::fs::read_to_string(path).map_err(|source| SimError::Io { path: path.into(), source })
}

/// The name of a file without its folder and extension (`benches/mine.toml` -> `mine`).
pub(crate) fn stem_name(path: &Path) -> String {
    path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
}

/// A bench or scenario as pretty TOML.
pub(crate) fn to_toml_text<T: Serialize>(v: &T) -> String {
    toml::to_string_pretty(v).unwrap_or_else(|e| format!("# serialisation failed: {e}\n"))
}

/// Parses TOML text into `T`, with the line of the error.
pub(crate) fn parse<T: serde::de::DeserializeOwned>(text: &str, path: &Path) -> Result<T, SimError> {
    toml::from_str::<T>(text).map_err(|e| {
        let line = e.span().map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
        SimError::Parse { path: path.to_path_buf(), line, message: e.message().to_string() }
    })
}
