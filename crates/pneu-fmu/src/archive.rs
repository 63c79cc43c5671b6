//! The `.fmu` archive: a zip of the model description, the library (the same for every
//! bench: it reads its bench from the resources) and the resources, written atomically.
//!
//! ```text
//! modelDescription.xml
//! binaries/linux64/pneu_fmu.so
//! resources/fmu.json        {"kind": "bench" | "controller", "pneu": version}
//! resources/bench.toml      the bench, complete (every field written out)
//! resources/motion.json     a bench FMU's imposed motion, when it carries one
//! resources/flow_table.csv  the flow table a bench's controller reads from a file, if any
//! ```

use std::io::Write;
use std::path::Path;

use pneu_sim::bench::{Bench, TableSource};
use pneu_sim::scenario::profile::PositionProfile;
use zip::write::SimpleFileOptions;

use crate::description::{MODEL_IDENTIFIER, model_description};
use crate::resources::{BENCH, META, MOTION, TABLE, read_bounded};
use crate::slave::Description;
use crate::variables::Kind;

/// The path of the library inside the archive.
pub fn binary_path() -> String {
    format!("binaries/linux64/{MODEL_IDENTIFIER}.so")
}

/// What goes into an archive: the description and the resource files.
#[derive(Debug, Clone)]
pub struct Contents {
    /// The FMU's description (built from the resources as the library will read them).
    pub description: Description,
    /// `(name in resources/, bytes)`.
    pub resources: Vec<(String, Vec<u8>)>,
}

/// The FMU `kind` of `bench`, a bench FMU carrying `motion` if given. A flow table the bench
/// reads from a file is copied into the resources.
pub fn contents(kind: Kind, bench: &Bench, motion: Option<PositionProfile>) -> Result<Contents, String> {
    let mut resources = Vec::new();
    let mut packed = bench.clone();
    if let Some(table) = packed.controller.unit_mut().table_source_mut()
        && let Some(TableSource::Csv(f)) = table
    {
        let bytes = read_bounded(Path::new(f.as_str()))?;
        resources.push((TABLE.to_string(), bytes));
        *f = TABLE.to_string();
    }
    let text = packed.to_toml();
    let hash = pneu_sim::report::content_hash(&text);
    let description = Description::new(kind, bench, motion.clone(), hash)?;
    resources.push((BENCH.to_string(), text.into_bytes()));
    let meta = serde_json::json!({ "kind": kind.name(), "pneu": env!("CARGO_PKG_VERSION") });
    resources.push((META.to_string(), meta.to_string().into_bytes()));
    if let Some(m) = &motion {
        let json = serde_json::to_string(m).map_err(|e| format!("the motion as JSON: {e}"))?;
        resources.push((MOTION.to_string(), json.into_bytes()));
    }
    Ok(Contents { description, resources })
}

/// The archive's bytes: `contents` with the library `binary`, its description dated `date`.
pub fn archive(c: &Contents, binary: &[u8], date: &str) -> Result<Vec<u8>, String> {
    let xml = model_description(&c.description, date).map_err(|e| format!("modelDescription.xml: {e}"))?;
    let mut z = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opt = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let exe = opt.unix_permissions(0o755);
    let mut add = |name: &str, bytes: &[u8], o: SimpleFileOptions| -> Result<(), String> {
        z.start_file(name, o).map_err(|e| format!("{name}: {e}"))?;
        z.write_all(bytes).map_err(|e| format!("{name}: {e}"))
    };
    add("modelDescription.xml", xml.as_bytes(), opt)?;
    add(&binary_path(), binary, exe)?;
    for (name, bytes) in &c.resources {
        add(&format!("resources/{name}"), bytes, opt)?;
    }
    let cursor = z.finish().map_err(|e| format!("the archive: {e}"))?;
    Ok(cursor.into_inner())
}

/// Writes the FMU to `out` atomically (a temporary file and a rename: an interrupted export
/// leaves no half archive under the final name).
pub fn export(c: &Contents, binary: &[u8], date: &str, out: &Path) -> Result<(), String> {
    if out.is_dir() {
        return Err(format!("{} is a folder: give the .fmu file to write", out.display()));
    }
    let bytes = archive(c, binary, date)?;
    pneu_sim::record::write_atomic(out, |w| w.write_all(&bytes)).map_err(|e| e.to_string())
}
