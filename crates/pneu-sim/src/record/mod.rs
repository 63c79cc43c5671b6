//! Records: the [`Trace`] of a run, and its CSV and MCAP writers (written atomically: a
//! temporary file, then a rename).

pub mod csv;
pub mod mcap;
pub mod trace;

pub use trace::{Signal, Trace};

use std::io::Write;
use std::path::Path;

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
