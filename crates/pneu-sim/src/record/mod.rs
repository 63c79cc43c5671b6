//! Records: the [`Trace`] of a run, and the output formats it is written in, each a
//! [`TraceWriter`] in a file of its own (CSV, MCAP, JSON Lines). Every file is written
//! atomically: a temporary file, then a rename.
//!
//! **Adding an output format** is its file (a unit struct implementing [`TraceWriter`]) and
//! one line in the registration list [`WRITERS`]: [`save`] and the Python `save` then write
//! it for its file extension.

pub mod cdr;
pub mod csv;
pub mod jsonl;
pub mod mcap;
pub mod mcap_file;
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

/// Where a run's rows go as it runs: a [`Trace`] in memory, or logs streamed to their files
/// with the report's judge beside them ([`crate::run::logged`]).
pub trait Recorder {
    /// Called once, before the first row: the signals of each row, the time between recorded
    /// rows (s) and the most rows the run records.
    fn begin(&mut self, signals: &[Signal], period_s: f64, rows: usize) -> Result<(), crate::error::SimError>;
    /// One recorded row: its time (s) and one value per signal (SI units).
    fn record(&mut self, t_s: f64, row: &[f64]) -> Result<(), crate::error::SimError>;
}

impl Recorder for Trace {
    fn begin(&mut self, signals: &[Signal], _period_s: f64, rows: usize) -> Result<(), crate::error::SimError> {
        *self = Trace::new(signals.to_vec(), rows);
        Ok(())
    }
    fn record(&mut self, t_s: f64, row: &[f64]) -> Result<(), crate::error::SimError> {
        self.push(t_s, row);
        Ok(())
    }
}

/// A byte sink a log is written to: a file or memory. MCAP seeks back to finish its
/// summary, so every sink can seek.
pub trait WriteSeek: Write + std::io::Seek {}
impl<T: Write + std::io::Seek + ?Sized> WriteSeek for T {}

/// What a log starts with, before its first row.
#[derive(Debug, Clone, Copy)]
pub struct Head<'a> {
    /// The signals, one per value of each row (name with unit suffix, group).
    pub signals: &'a [Signal],
    /// Text to store beside the data where the format has room (see [`Columns::metadata`]).
    pub metadata: &'a BTreeMap<String, String>,
}

/// A log being written a row at a time, so that a run of any length streams to its file
/// with bounded memory.
pub trait RowWriter {
    /// Writes one row: its time (s) and one value per signal of the [`Head`] (SI units).
    fn row(&mut self, t_s: f64, values: &[f64]) -> std::io::Result<()>;
    /// Ends the log (a format's closing records); the sink is flushed by its owner.
    fn finish(self: Box<Self>) -> std::io::Result<()>;
}

/// An output format of a trace.
pub trait TraceWriter: Sync {
    /// The format's name (`"csv"`), also the file extension that picks it by default
    /// (`"mcap-cdr"` is picked by name only; its files end in `.mcap`).
    fn name(&self) -> &'static str;
    /// Starts a log of `head`'s signals in `out` (a buffered file or memory; [`save`] and
    /// [`AtomicFile`] make it atomic); its rows follow through the [`RowWriter`].
    fn open<'w>(&self, head: &Head<'_>, out: &'w mut dyn WriteSeek) -> std::io::Result<Box<dyn RowWriter + 'w>>;
}

// --8<-- [start:writers]
/// The registration list of output formats.
pub const WRITERS: &[&dyn TraceWriter] = &[&csv::Csv, &mcap::Mcap, &mcap::McapCdr, &jsonl::JsonLines];
// --8<-- [end:writers]

/// The writer of format `name` (a [`TraceWriter::name`]).
pub fn writer(name: &str) -> Result<&'static dyn TraceWriter, crate::error::SimError> {
    WRITERS.iter().copied().find(|w| w.name() == name).ok_or_else(|| crate::error::SimError::Unknown {
        kind: "output format",
        name: name.to_string(),
        known: WRITERS.iter().map(|w| w.name().to_string()).collect(),
    })
}

/// An error unless a row has `width` values.
fn check_width(values: &[f64], width: usize) -> std::io::Result<()> {
    if values.len() == width {
        return Ok(());
    }
    Err(std::io::Error::new(
        std::io::ErrorKind::InvalidInput,
        format!("a row has {} values for {width} signals", values.len()),
    ))
}

/// Writes `cols` in `format` to `out`, row by row.
pub fn write_columns(format: &dyn TraceWriter, cols: &Columns<'_>, out: &mut dyn WriteSeek) -> std::io::Result<()> {
    cols.check()?;
    let mut w = format.open(&Head { signals: cols.signals, metadata: cols.metadata }, out)?;
    let mut row = vec![0.0; cols.columns.len()];
    for (i, t) in cols.time_s.iter().enumerate() {
        for (v, c) in row.iter_mut().zip(cols.columns) {
            *v = c[i];
        }
        w.row(*t, &row)?;
    }
    w.finish()
}

/// Writes `cols` to `path` in `format`, atomically ([`write_atomic`]).
pub fn save(format: &dyn TraceWriter, cols: &Columns<'_>, path: &Path) -> std::io::Result<()> {
    cols.check()?;
    write_atomic(path, |w| write_columns(format, cols, w))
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
/// - A missing folder is made; a folder at `path`, or a file where a folder of it should be,
///   is an error before anything is written.
/// - The temporary file is removed on any failure, the rename's included, and the error names
///   `path`.
/// - Temporary files of earlier writes to the same `path` whose process is gone (killed
///   mid-write) are removed first, where the system shows its processes (`/proc`).
pub fn write_atomic(path: &Path, write: impl FnOnce(&mut dyn WriteSeek) -> std::io::Result<()>) -> std::io::Result<()> {
    let mut f = AtomicFile::create(path)?;
    match write(f.writer()) {
        Ok(()) => f.commit(),
        Err(e) => Err(f.named(e)),
    }
}

/// A file being written atomically, for a writer that outlives one call (a log streamed as a
/// run goes): [`write_atomic`]'s temporary file, kept open. [`AtomicFile::commit`] flushes,
/// syncs and renames it to its path; dropped uncommitted (a failed run), it is removed and
/// the path keeps what it had.
#[derive(Debug)]
pub struct AtomicFile {
    path: std::path::PathBuf,
    file: std::io::BufWriter<std::fs::File>,
    tmp: TmpFile,
}

/// The temporary file's path, removed on drop unless renamed.
#[derive(Debug)]
struct TmpFile(Option<std::path::PathBuf>);

impl Drop for TmpFile {
    fn drop(&mut self) {
        if let Some(p) = self.0.take() {
            let _ = std::fs::remove_file(p);
        }
    }
}

impl AtomicFile {
    /// Opens the temporary file of `path`, after [`write_atomic`]'s checks.
    pub fn create(path: &Path) -> std::io::Result<AtomicFile> {
        let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        check_writable(path, dir)?;
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
        remove_stale(dir, &name);
        let tmp = TmpFile(Some(dir.join(format!(".{name}{TMP_MARKER}{}", std::process::id()))));
        let file = match tmp.0.as_deref().map(std::fs::File::create) {
            Some(Ok(f)) => std::io::BufWriter::new(f),
            Some(Err(e)) => return Err(named(path, e)),
            None => return Err(named(path, std::io::Error::other("no temporary file"))),
        };
        Ok(AtomicFile { path: path.to_path_buf(), file, tmp })
    }

    /// The buffered temporary file.
    pub fn writer(&mut self) -> &mut dyn WriteSeek {
        &mut self.file
    }

    /// Flushes and syncs the file, then renames it to its path; on failure the temporary file
    /// is removed and the error names the path.
    pub fn commit(self) -> std::io::Result<()> {
        let AtomicFile { path, file, mut tmp } = self;
        let result = (|| {
            file.into_inner().map_err(|e| e.into_error())?.sync_all()?;
            match tmp.0.as_deref() {
                Some(t) => std::fs::rename(t, &path),
                None => Ok(()),
            }
        })();
        match result {
            Ok(()) => {
                tmp.0 = None;
                Ok(())
            }
            Err(e) => Err(named(&path, e)),
        }
    }

    /// `e`, naming the path; the temporary file goes when `self` is dropped.
    pub fn named(&self, e: std::io::Error) -> std::io::Error {
        named(&self.path, e)
    }
}

/// `e` with `path` named.
fn named(path: &Path, e: std::io::Error) -> std::io::Error {
    std::io::Error::new(e.kind(), format!("{}: {e}", path.display()))
}

/// Checks, before anything is written, that `path` can be written as a file in `dir`: not a
/// folder, and no file where a folder should be; a missing `dir` is created. The error names
/// both in the user's terms.
fn check_writable(path: &Path, dir: &Path) -> std::io::Result<()> {
    use std::io::{Error, ErrorKind};
    if path.is_dir() {
        return Err(Error::new(
            ErrorKind::IsADirectory,
            format!("{} is a folder: give the file to write", path.display()),
        ));
    }
    if dir.exists() && !dir.is_dir() {
        return Err(Error::new(
            ErrorKind::NotADirectory,
            format!("{}: {} is a file, not a folder", path.display(), dir.display()),
        ));
    }
    // a missing folder is made, as the Python writers make it; a file in its way is named
    if let Some(file) = dir.ancestors().find(|a| a.exists()).filter(|a| !a.is_dir()) {
        return Err(Error::new(
            ErrorKind::NotADirectory,
            format!("{}: {} is a file, not a folder", path.display(), file.display()),
        ));
    }
    std::fs::create_dir_all(dir).map_err(|e| {
        Error::new(e.kind(), format!("{}: the folder {} cannot be made: {e}", path.display(), dir.display()))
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

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn tempdir() -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("pneu-atomic-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_failed_write_keeps_the_old_file_and_unwritable_paths_are_named() {
        let d = tempdir();
        let f = d.join("a.txt");
        write_text_atomic(&f, "old").unwrap();
        // a writer that fails halfway leaves the old file whole and no temporary behind
        let e = write_atomic(&f, |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("disk full"))
        })
        .unwrap_err();
        assert!(e.to_string().contains("a.txt") && e.to_string().contains("disk full"), "{e}");
        assert_eq!(std::fs::read_to_string(&f).unwrap(), "old");
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
        write_text_atomic(&f, "new").unwrap();
        assert_eq!(std::fs::read_to_string(&f).unwrap(), "new");
        // a folder, a file standing where the folder should be, a missing folder: each named
        let e = write_text_atomic(&d, "x").unwrap_err().to_string();
        assert!(e.contains("is a folder: give the file to write"), "{e}");
        let e = write_text_atomic(&f.join("b.txt"), "x").unwrap_err().to_string();
        assert!(e.contains("a.txt is a file, not a folder"), "{e}");
        // a missing folder is made
        write_text_atomic(&d.join("new/deeper/b.txt"), "x").unwrap();
        assert_eq!(std::fs::read_to_string(d.join("new/deeper/b.txt")).unwrap(), "x");
        std::fs::remove_dir_all(&d).unwrap();
    }
}
