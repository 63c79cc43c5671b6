//! The text files benches and scenarios are written in: reading a file with its name in the
//! error, TOML parsing with the line of the error, and writing TOML. A room below the bench,
//! the scenario and the catalogue, which all read and write these files.

use std::path::Path;

use serde::Serialize;

use crate::error::SimError;

/// Largest bench, scenario, catalogue or flow-table file read (bytes): a bench is a few kB, a
/// scenario with a long inline waveform some tens of MB.
pub const MAX_TEXT_BYTES: u64 = 256 << 20;
/// Largest log file read (bytes): hours of a kHz log.
pub const MAX_LOG_BYTES: u64 = 4 << 30;

/// Reads a text file of at most [`MAX_TEXT_BYTES`], naming it in the error (a link to
/// `/dev/zero` is refused, not read for ever).
pub(crate) fn read_text(path: &Path) -> Result<String, SimError> {
    read_text_at_most(path, MAX_TEXT_BYTES, "a file pneu reads as text")
}

/// The bytes of a file of at most `max` bytes (read bounded, as [`read_text_at_most`] reads text).
pub fn read_bytes_at_most(path: &Path, max: u64, what: &str) -> Result<Vec<u8>, SimError> {
    use std::io::Read;
    let io = |source| SimError::Io { path: path.into(), source };
    let mut bytes = Vec::new();
    std::fs::File::open(path).map_err(io)?.take(max + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > max {
        return Err(SimError::Parse {
            path: path.into(),
            line: None,
            message: format!("more than {max} bytes; {what} may have at most that"),
        });
    }
    Ok(bytes)
}

/// A text file of at most `max` bytes: a longer file (or a device that never ends) is
/// refused after reading `max + 1` bytes, never loaded whole.
pub fn read_text_at_most(path: &Path, max: u64, what: &str) -> Result<String, SimError> {
    let bytes = read_bytes_at_most(path, max, what)?;
    String::from_utf8(bytes).map_err(|_| SimError::Io {
        path: path.into(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, "stream did not contain valid UTF-8"),
    })
}

/// The name of a file without its folder and extension (`benches/mine.toml` -> `mine`).
pub(crate) fn stem_name(path: &Path) -> String {
    path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
}

/// A bench or scenario as pretty TOML.
pub(crate) fn to_toml_text<T: Serialize>(v: &T) -> String {
    toml::to_string_pretty(v).unwrap_or_else(|e| format!("# serialisation failed: {e}\n"))
}

/// Parses a document given as JSON (what the Python objects hold) into `T`, or says which
/// field is wrong: `(path, message)`, the path dotted (`cylinder.bore_mm`, `force[1].time_s`;
/// `.` for the whole document).
pub fn parse_json_at<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, (String, String)> {
    let mut de = serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let inner = e.inner().to_string();
        // serde_json ends its message with the position in the (one-line) text: not the user's
        let message = inner.rsplit_once(" at line ").map_or(inner.as_str(), |(m, _)| m).to_string();
        (e.path().to_string(), message)
    })
}

/// [`parse_json_at`] with the error as a [`SimError`] labelled `what`
/// (`bench: cylinder.bore_mm: unknown field ...`).
pub(crate) fn parse_json<T: serde::de::DeserializeOwned>(text: &str, what: &str) -> Result<T, SimError> {
    parse_json_at(text).map_err(|(path, message)| SimError::Parse {
        path: what.into(),
        line: None,
        message: if path == "." { message } else { format!("{path}: {message}") },
    })
}

/// Parses TOML text into `T`, with the line of the error.
pub(crate) fn parse<T: serde::de::DeserializeOwned>(text: &str, path: &Path) -> Result<T, SimError> {
    toml::from_str::<T>(text).map_err(|e| {
        let line = e.span().map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
        SimError::Parse { path: path.to_path_buf(), line, message: e.message().to_string() }
    })
}
