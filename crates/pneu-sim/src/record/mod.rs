//! Records: the [`Trace`] of a run, and the output formats it is written in, each a
//! [`TraceWriter`] in a file of its own (CSV, MCAP, JSON Lines). Every file is written
//! atomically: a temporary file, then a rename.
//!
//! **Adding an output format** is its file (a unit struct implementing [`TraceWriter`]) and
//! one line in the registration list [`WRITERS`]: [`save`] and the Python `save` then write
//! it for its file extension.

pub mod csv;
pub mod jsonl;
pub mod mcap;
pub mod trace;

pub use trace::{Signal, Trace};

use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;

/// The columns of a record, borrowed: what every [`TraceWriter`] writes.
#[derive(Debug, Clone, Copy)]
pub struct Columns<'a> {
    /// Sample times (s).
    pub time_s: &'a [f64],
    /// The signals, one per column (name with unit suffix, group).
    pub signals: &'a [Signal],
    /// One column per signal, each as long as `time_s` (SI units).
    pub columns: &'a [&'a [f64]],
    /// Text to store beside the data where the format has room (the bench and scenario as
    /// TOML); formats without it leave it out.
    pub metadata: &'a BTreeMap<String, String>,
}

impl Columns<'_> {
    /// Checks that there is one column per signal and each is as long as `time_s`.
    pub fn check(&self) -> std::io::Result<()> {
        if self.columns.len() != self.signals.len() || self.columns.iter().any(|c| c.len() != self.time_s.len()) {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "every signal column must be as long as time_s",
            ));
        }
        Ok(())
    }
}

/// An output format of a trace.
pub trait TraceWriter: Sync {
    /// The format's name (`"csv"`), also its file extension.
    fn name(&self) -> &'static str;
    /// Writes `cols` to `out` (a buffered file or memory; [`save`] makes it atomic).
    fn write(&self, cols: &Columns<'_>, out: &mut dyn Write) -> std::io::Result<()>;
}

// --8<-- [start:writers]
/// The registration list of output formats.
pub const WRITERS: &[&dyn TraceWriter] = &[&csv::Csv, &mcap::Mcap, &jsonl::JsonLines];
// --8<-- [end:writers]

/// The writer of format `name` (a [`TraceWriter::name`]).
pub fn writer(name: &str) -> Result<&'static dyn TraceWriter, crate::error::SimError> {
    WRITERS.iter().copied().find(|w| w.name() == name).ok_or_else(|| crate::error::SimError::Unknown {
        kind: "output format",
        name: name.to_string(),
        known: WRITERS.iter().map(|w| w.name().to_string()).collect(),
    })
}

/// Writes `cols` to `path` in `format`, atomically ([`write_atomic`]).
pub fn save(format: &dyn TraceWriter, cols: &Columns<'_>, path: &Path) -> std::io::Result<()> {
    cols.check()?;
    write_atomic(path, |w| format.write(cols, w))
}

/// Writes `trace` to `path` in `format`, atomically, with no metadata.
pub fn save_trace(format: &dyn TraceWriter, trace: &Trace, path: &Path) -> std::io::Result<()> {
    let columns = trace.columns();
    let metadata = BTreeMap::new();
    save(
        format,
        &Columns { time_s: &trace.time_s, signals: trace.signals(), columns: &columns, metadata: &metadata },
        path,
    )
}

/// The marker in the names of temporary files: `.NAME.pneu-tmp.PID` next to `NAME`.
pub const TMP_MARKER: &str = ".pneu-tmp.";

/// Writes to `path` through a temporary file in the same folder (`.NAME.pneu-tmp.PID`) and a
/// rename, so an interrupted run never leaves a truncated file under the final name.
///
/// - The temporary file is removed on any failure, the rename's included (a directory at
///   `path`), and the error names `path`.
/// - Temporary files of earlier writes to the same `path` whose process is gone (killed
///   mid-write) are removed first, where the system shows its processes (`/proc`).
pub fn write_atomic(path: &Path, write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> std::io::Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    remove_stale(dir, &name);
    let tmp = dir.join(format!(".{name}{TMP_MARKER}{}", std::process::id()));
    let result = (|| {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        write(&mut f)?;
        f.flush()?;
        f.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        std::io::Error::new(e.kind(), format!("{}: {e}", path.display()))
    })
}

/// Removes `.NAME.pneu-tmp.PID` files in `dir` whose process no longer runs.
fn remove_stale(dir: &Path, name: &str) {
    let proc = Path::new("/proc");
    if !proc.is_dir() {
        return;
    }
    let prefix = format!(".{name}{TMP_MARKER}");
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let file = e.file_name().to_string_lossy().into_owned();
        let Some(pid) = file.strip_prefix(&prefix).and_then(|p| p.parse::<u32>().ok()) else { continue };
        if pid != std::process::id() && !proc.join(pid.to_string()).exists() {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// Writes `text` to `path` atomically ([`write_atomic`]).
pub fn write_text_atomic(path: &Path, text: &str) -> std::io::Result<()> {
    write_atomic(path, |w| w.write_all(text.as_bytes()))
}
