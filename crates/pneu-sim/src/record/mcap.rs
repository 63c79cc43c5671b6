//! MCAP export of a [`Trace`] for Foxglove: one channel per signal group (`/state`,
//! `/measurement`, `/reference`, `/command`, `/controller`, ...), nanosecond log times,
//! zstd-compressed chunks (no message indexes), and a `pneu` metadata record (the pneu
//! version, every signal's unit as JSON, and what the caller adds: the bench and scenario as
//! TOML). Foxglove's Plot panel shows e.g. `/state.position_m`. This file says what the
//! channels and messages are; [`super::mcap_file`] writes the container.
//!
//! Two message encodings, one container:
//! - [`Mcap`] (`mcap`, the default): JSON messages with a JSON schema whose properties carry
//!   each signal's unit in their description; readable by any JSON tool, and a value that is
//!   not finite becomes `null`.
//! - [`McapCdr`] (`mcap-cdr`): ROS 2 messages, a `float64` per signal in CDR ([`super::cdr`]);
//!   about a third of the bytes to compress, faster to write, the values bit for
//!   bit, NaN included. For long runs at the full log rate.

use super::mcap_file::McapFile;
use super::{Columns, Head, RowWriter, Signal, Trace, TraceWriter, WriteSeek};
use std::collections::BTreeMap;
use std::io::Cursor;

/// The zstd level of the chunks. Measured on `pneu reproduce`'s logs (300 MB of JSON
/// uncompressed): the crate's defaults (level 3, message indexes) give 72 MB; level 9 with
/// 4 MiB chunks 68 MB; without the message indexes 46 MB, in the same 9 s. On a 10-minute
/// \[Abry16\] test 5 (300 000 rows), level 9 took 14.2 s and gave 115.7 MB, level 3 6.6 s and
/// 130.9 MB, level 1 6.1 s and 107.9 MB: level 1 is both the fastest and the smallest here,
/// and compression was three quarters of a long run's time at level 9.
const ZSTD_LEVEL: i32 = 1;
/// Chunk size (bytes before compression): 4 MiB, larger than the mcap crate's default so
/// that the compressor sees more of each channel's repeats. A streamed log holds three such
/// buffers in memory ([`McapFile`]: one being gathered, one being compressed, one spare).
const CHUNK_BYTES: usize = 4 << 20;
// No message indexes: they are optional in MCAP (readers find messages through the chunk
// indexes, which stay), they are not compressed, and at 16 bytes a message they were half of
// the compressed file.

/// An MCAP write failure.
#[derive(Debug)]
pub struct McapError(pub String);

impl std::fmt::Display for McapError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "MCAP: {}", self.0)
    }
}

impl std::error::Error for McapError {}

/// The MCAP format (`.mcap`) with JSON messages, with the metadata in the `pneu` metadata
/// record.
#[derive(Debug, Clone, Copy)]
pub struct Mcap;

/// The MCAP format with ROS 2 CDR messages (`mcap-cdr`; files still end in `.mcap`), with
/// the same channels, times and metadata record as [`Mcap`].
#[derive(Debug, Clone, Copy)]
pub struct McapCdr;

/// How a channel's messages are encoded.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Encoding {
    Json,
    Cdr,
}

impl TraceWriter for Mcap {
    fn name(&self) -> &'static str {
        "mcap"
    }

    fn open<'w>(&self, head: &Head<'_>, out: &'w mut dyn WriteSeek) -> std::io::Result<Box<dyn RowWriter + 'w>> {
        open(Encoding::Json, head, out)
    }
}

impl TraceWriter for McapCdr {
    fn name(&self) -> &'static str {
        "mcap-cdr"
    }

    fn open<'w>(&self, head: &Head<'_>, out: &'w mut dyn WriteSeek) -> std::io::Result<Box<dyn RowWriter + 'w>> {
        open(Encoding::Cdr, head, out)
    }
}

/// Starts an MCAP log of `head`'s signals with messages in `encoding`.
fn open<'w>(
    encoding: Encoding,
    head: &Head<'_>,
    out: &'w mut dyn WriteSeek,
) -> std::io::Result<Box<dyn RowWriter + 'w>> {
    let signals = head.signals;
    let mut groups: Vec<&'static str> = Vec::new();
    for s in signals {
        if !groups.contains(&s.group) {
            groups.push(s.group);
        }
    }
    let library = concat!("pneu/", env!("CARGO_PKG_VERSION"));
    let mut w = McapFile::new(out, library, CHUNK_BYTES, ZSTD_LEVEL)?;
    let mut channels = Vec::new();
    for g in &groups {
        let idx: Vec<usize> = (0..signals.len()).filter(|&i| signals[i].group == *g).collect();
        let fields = idx.iter().map(|&i| (signals[i].name, i)).collect();
        if encoding == Encoding::Cdr {
            let units: Vec<(&str, &str)> = idx.iter().map(|&i| (signals[i].name, signals[i].unit())).collect();
            let text = super::cdr::schema(&units);
            let sid = w.add_schema(&super::cdr::schema_name(g), super::cdr::SCHEMA_ENCODING, text.as_bytes())?;
            let id = w.add_channel(sid, &format!("/{g}"), super::cdr::MESSAGE_ENCODING)?;
            channels.push(Channel { id, fields });
            continue;
        }
        let mut props = serde_json::Map::new();
        for &i in &idx {
            let s = signals[i];
            let unit = s.unit();
            let description = if unit.is_empty() { s.name.to_string() } else { format!("{} [{unit}]", s.name) };
            // null: a value that was not finite
            props.insert(
                s.name.to_string(),
                serde_json::json!({ "type": ["number", "null"], "description": description }),
            );
        }
        let schema = serde_json::json!({ "type": "object", "title": format!("pneu.{g}"), "properties": props });
        let sid = w.add_schema(&format!("pneu.{g}"), "jsonschema", schema.to_string().as_bytes())?;
        let id = w.add_channel(sid, &format!("/{g}"), "json")?;
        channels.push(Channel { id, fields });
    }
    let mut meta = head.metadata.clone();
    meta.insert("pneu_version".into(), env!("CARGO_PKG_VERSION").into());
    let units: serde_json::Map<String, serde_json::Value> =
        signals.iter().map(|s| (s.name.to_string(), serde_json::Value::from(s.unit()))).collect();
    meta.insert("units".into(), serde_json::Value::Object(units).to_string());
    w.write_metadata("pneu", &meta)?;
    let width = signals.len();
    Ok(Box::new(Messages { w, encoding, channels, width, sequence: 0, text: String::new(), bytes: Vec::new() }))
}

/// One channel: its id and its fields (name, index in the row).
struct Channel {
    id: u16,
    fields: Vec<(&'static str, usize)>,
}

/// The messages of an MCAP log: a message per channel a row.
struct Messages<'w> {
    w: McapFile<'w>,
    encoding: Encoding,
    channels: Vec<Channel>,
    width: usize,
    sequence: u32,
    /// A JSON message being written.
    text: String,
    /// A CDR message being written.
    bytes: Vec<u8>,
}

impl RowWriter for Messages<'_> {
    fn row(&mut self, t_s: f64, values: &[f64]) -> std::io::Result<()> {
        super::check_width(values, self.width)?;
        let mut number = zmij::Buffer::new();
        let ns = (t_s * 1e9).round().max(0.0) as u64;
        for ch in &self.channels {
            if self.encoding == Encoding::Cdr {
                super::cdr::encode(ch.fields.iter().map(|(_, i)| values[*i]), &mut self.bytes);
                self.w.message(ch.id, self.sequence, ns, &self.bytes)?;
                continue;
            }
            let buf = &mut self.text;
            buf.clear();
            buf.push('{');
            for (k, (n, i)) in ch.fields.iter().enumerate() {
                if k > 0 {
                    buf.push(',');
                }
                let v = values[*i];
                buf.push('"');
                buf.push_str(n);
                buf.push_str("\":");
                // JSON has no NaN: non-finite values become null
                buf.push_str(if v.is_finite() { number.format_finite(v) } else { "null" });
            }
            buf.push('}');
            self.w.message(ch.id, self.sequence, ns, buf.as_bytes())?;
        }
        self.sequence = self.sequence.wrapping_add(1);
        Ok(())
    }

    fn finish(self: Box<Self>) -> std::io::Result<()> {
        self.w.finish()
    }
}

/// Serialises `trace` to MCAP bytes (metadata: the version and units only).
pub fn to_mcap(trace: &Trace) -> Result<Vec<u8>, McapError> {
    let cols: Vec<&[f64]> = trace.columns();
    columns_to_mcap(&trace.time_s, trace.signals(), &cols, &BTreeMap::new())
}

/// Serialises columns (one per signal, each as long as `time_s`) to MCAP bytes, with
/// `metadata` (e.g. `bench`, `scenario` as TOML) added to the `pneu` metadata record.
pub fn columns_to_mcap(
    time_s: &[f64],
    signals: &[Signal],
    columns: &[&[f64]],
    metadata: &BTreeMap<String, String>,
) -> Result<Vec<u8>, McapError> {
    let cols = Columns { time_s, signals, columns, metadata };
    let mut out = Cursor::new(Vec::new());
    super::write_columns(&Mcap, &cols, &mut out).map_err(|e| McapError(e.to_string().replace("MCAP: ", "")))?;
    Ok(out.into_inner())
}
