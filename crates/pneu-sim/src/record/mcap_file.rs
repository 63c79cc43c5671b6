//! The MCAP container of pneu's logs, written a chunk at a time: the file's records (MCAP
//! format version 0), with each chunk of messages gathered in memory and compressed by zstd
//! in one call, on a thread of its own while the next chunk is gathered.
//!
//! Why not the `mcap` crate's writer (0.26, which pneu still uses to read): it hands each
//! message to its streaming compressor in seven writes (opcode, length, four header fields,
//! data), 35 a row of pneu's log, and each write runs zstd's streaming entry point. On an
//! hour of \[Abry16\] test 5 that per-write path was about a third of the run's time
//! (BENCHMARKS.md). Here a message is appended to the chunk's buffer, and the buffer is
//! compressed once when it holds [`McapFile::new`]'s `chunk_bytes`. The compression runs
//! beside the simulation on the second core; the bytes do not depend on it.
//!
//! The layout is the one that writer gave, so readers see the same file:
//! - the magic, a Header record, the Schema and Channel records, the Metadata records;
//! - the Chunks (zstd, each with its CRC; no message indexes, which are optional);
//! - a Data End record with the data section's CRC;
//! - the summary: Schemas, Channels, Statistics, a Chunk Index per chunk, a Metadata Index per
//!   metadata record, and a Summary Offset per group;
//! - the Footer with the summary's CRC, and the magic.
//!
//! Every count and length is checked to fit its field before it is written, so a log too
//! large for the format is an error, never a wrapped number.

use std::collections::BTreeMap;
use std::io;

use super::WriteSeek;

const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

/// Record opcodes of the MCAP specification.
mod op {
    pub const HEADER: u8 = 0x01;
    pub const FOOTER: u8 = 0x02;
    pub const SCHEMA: u8 = 0x03;
    pub const CHANNEL: u8 = 0x04;
    pub const MESSAGE: u8 = 0x05;
    pub const CHUNK: u8 = 0x06;
    pub const CHUNK_INDEX: u8 = 0x08;
    pub const STATISTICS: u8 = 0x0B;
    pub const METADATA: u8 = 0x0C;
    pub const METADATA_INDEX: u8 = 0x0D;
    pub const SUMMARY_OFFSET: u8 = 0x0E;
    pub const DATA_END: u8 = 0x0F;
}

fn too_large(what: &str) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, format!("MCAP: {what} does not fit its field"))
}

/// Appends MCAP primitive fields (little-endian) to a record's body.
#[derive(Default)]
struct Body(Vec<u8>);

impl Body {
    fn u8(&mut self, v: u8) -> &mut Self {
        self.0.push(v);
        self
    }
    fn u16(&mut self, v: u16) -> &mut Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn u32(&mut self, v: u32) -> &mut Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn u64(&mut self, v: u64) -> &mut Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    /// A `uint32` byte length, then the bytes.
    fn bytes32(&mut self, b: &[u8]) -> io::Result<&mut Self> {
        self.u32(u32::try_from(b.len()).map_err(|_| too_large("a string or byte array"))?);
        self.0.extend_from_slice(b);
        Ok(self)
    }
    fn string(&mut self, s: &str) -> io::Result<&mut Self> {
        self.bytes32(s.as_bytes())
    }
    /// A `Map<string, string>`: its `uint32` byte length, then key and value strings.
    fn string_map(&mut self, m: &BTreeMap<String, String>) -> io::Result<&mut Self> {
        let mut inner = Body::default();
        for (k, v) in m {
            inner.string(k)?.string(v)?;
        }
        self.bytes32(&inner.0)
    }
}

/// One chunk's entry in the summary.
struct ChunkEntry {
    start_ns: u64,
    end_ns: u64,
    offset: u64,
    length: u64,
    compressed: u64,
    uncompressed: u64,
}

/// An MCAP file being written to `out`, a chunk of messages at a time.
pub struct McapFile<'w> {
    out: &'w mut dyn WriteSeek,
    /// Bytes written so far (the next record's offset).
    at: u64,
    /// CRC32 of every byte written so far (the data section's CRC until the Data End).
    crc: crc32fast::Hasher,
    chunk_bytes: usize,
    /// The records of the chunk being gathered, uncompressed.
    chunk: Vec<u8>,
    chunk_times: Option<(u64, u64)>,
    /// The compressor thread, and the times of the chunk it holds, if any.
    worker: Worker,
    in_flight: Option<(u64, u64)>,
    /// The Schema and Channel records as written, repeated in the summary.
    schemas: Vec<Vec<u8>>,
    channels: Vec<Vec<u8>>,
    metadata: Vec<(u64, u64, String)>,
    chunks: Vec<ChunkEntry>,
    /// Messages per channel (index: channel id - 1), and of the whole file.
    counts: Vec<u64>,
    messages: u64,
    times: Option<(u64, u64)>,
}

impl<'w> McapFile<'w> {
    /// Starts a file in `out`: the magic and a Header record naming `library`. Chunks are
    /// compressed at zstd `zstd_level` once they hold `chunk_bytes` of records.
    pub fn new(out: &'w mut dyn WriteSeek, library: &str, chunk_bytes: usize, zstd_level: i32) -> io::Result<Self> {
        let mut f = McapFile {
            out,
            at: 0,
            crc: crc32fast::Hasher::new(),
            chunk_bytes,
            chunk: Vec::with_capacity(chunk_bytes + 4096),
            chunk_times: None,
            worker: Worker::start(zstd_level, chunk_bytes)?,
            in_flight: None,
            schemas: Vec::new(),
            channels: Vec::new(),
            metadata: Vec::new(),
            chunks: Vec::new(),
            counts: Vec::new(),
            messages: 0,
            times: None,
        };
        f.raw(MAGIC)?;
        let mut b = Body::default();
        b.string("")?.string(library)?;
        f.record(op::HEADER, &b.0)?;
        Ok(f)
    }

    /// Writes `bytes` to the file, counted and into the running CRC.
    fn raw(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.out.write_all(bytes)?;
        self.crc.update(bytes);
        self.at += bytes.len() as u64;
        Ok(())
    }

    /// Writes one record: its opcode, its `uint64` length and `body`.
    fn record(&mut self, opcode: u8, body: &[u8]) -> io::Result<()> {
        let mut head = [0u8; 9];
        head[0] = opcode;
        head[1..].copy_from_slice(&(body.len() as u64).to_le_bytes());
        self.raw(&head)?;
        self.raw(body)
    }

    /// Adds a schema (`name`, its `encoding` and `data`) and returns its id (1, 2, ...).
    pub fn add_schema(&mut self, name: &str, encoding: &str, data: &[u8]) -> io::Result<u16> {
        let id = u16::try_from(self.schemas.len() + 1).map_err(|_| too_large("the schema count"))?;
        let mut b = Body::default();
        b.u16(id).string(name)?.string(encoding)?.bytes32(data)?;
        self.record(op::SCHEMA, &b.0)?;
        self.schemas.push(b.0);
        Ok(id)
    }

    /// Adds a channel on `topic` with messages in `encoding` under schema `schema_id`, and
    /// returns its id (1, 2, ...).
    pub fn add_channel(&mut self, schema_id: u16, topic: &str, encoding: &str) -> io::Result<u16> {
        let id = u16::try_from(self.channels.len() + 1).map_err(|_| too_large("the channel count"))?;
        let mut b = Body::default();
        b.u16(id).u16(schema_id).string(topic)?.string(encoding)?.string_map(&BTreeMap::new())?;
        self.record(op::CHANNEL, &b.0)?;
        self.channels.push(b.0);
        self.counts.push(0);
        Ok(id)
    }

    /// Writes a Metadata record `name` holding `metadata`.
    pub fn write_metadata(&mut self, name: &str, metadata: &BTreeMap<String, String>) -> io::Result<()> {
        let mut b = Body::default();
        b.string(name)?.string_map(metadata)?;
        let (offset, length) = (self.at, 9 + b.0.len() as u64);
        self.record(op::METADATA, &b.0)?;
        self.metadata.push((offset, length, name.to_string()));
        Ok(())
    }

    /// Appends a message of channel `channel_id` (from [`McapFile::add_channel`]) with its
    /// `sequence` number, its log and publish time `time_ns` and `data`, to the chunk being
    /// gathered; the chunk is compressed and written once it is full.
    #[inline]
    pub fn message(&mut self, channel_id: u16, sequence: u32, time_ns: u64, data: &[u8]) -> io::Result<()> {
        let Some(count) = self.counts.get_mut(usize::from(channel_id).wrapping_sub(1)) else {
            return Err(io::Error::new(io::ErrorKind::InvalidInput, format!("MCAP: no channel {channel_id}")));
        };
        *count += 1;
        self.messages += 1;
        let c = &mut self.chunk;
        c.push(op::MESSAGE);
        c.extend_from_slice(&(22 + data.len() as u64).to_le_bytes());
        c.extend_from_slice(&channel_id.to_le_bytes());
        c.extend_from_slice(&sequence.to_le_bytes());
        c.extend_from_slice(&time_ns.to_le_bytes());
        c.extend_from_slice(&time_ns.to_le_bytes());
        c.extend_from_slice(data);
        self.chunk_times = Some(match self.chunk_times {
            None => (time_ns, time_ns),
            Some((a, b)) => (a.min(time_ns), b.max(time_ns)),
        });
        if self.chunk.len() >= self.chunk_bytes {
            self.flush_chunk()?;
        }
        Ok(())
    }

    /// Hands the gathered records to the compressor thread, after writing the chunk it held
    /// before: one chunk is compressed while the next is gathered, and they are written in
    /// order.
    fn flush_chunk(&mut self) -> io::Result<()> {
        let Some(times) = self.chunk_times.take() else {
            return Ok(());
        };
        self.write_in_flight()?;
        let records = std::mem::replace(&mut self.chunk, self.worker.spare.take().unwrap_or_default());
        self.worker.send(records)?;
        self.in_flight = Some(times);
        Ok(())
    }

    /// Waits for the chunk the compressor thread holds, if any, and writes its Chunk record.
    fn write_in_flight(&mut self) -> io::Result<()> {
        let Some((start_ns, end_ns)) = self.in_flight.take() else {
            return Ok(());
        };
        let done = self.worker.receive()?;
        let (uncompressed, compressed) = (done.records.len() as u64, done.compressed.len() as u64);
        let mut b = Body::default();
        b.u64(start_ns).u64(end_ns).u64(uncompressed).u32(done.crc).string("zstd")?;
        b.u64(compressed);
        let offset = self.at;
        let mut head = [0u8; 9];
        head[0] = op::CHUNK;
        head[1..].copy_from_slice(&(b.0.len() as u64 + compressed).to_le_bytes());
        self.raw(&head)?;
        self.raw(&b.0)?;
        self.raw(&done.compressed)?;
        let length = self.at - offset;
        self.chunks.push(ChunkEntry { start_ns, end_ns, offset, length, compressed, uncompressed });
        self.times = Some(match self.times {
            None => (start_ns, end_ns),
            Some((a, b)) => (a.min(start_ns), b.max(end_ns)),
        });
        self.worker.recycle(done);
        Ok(())
    }

    /// Ends the file: the last chunk, the Data End, the summary, the Footer and the magic.
    pub fn finish(mut self) -> io::Result<()> {
        self.flush_chunk()?;
        self.write_in_flight()?;
        let data_crc = self.crc.clone().finalize();
        let mut b = Body::default();
        b.u32(data_crc);
        self.record(op::DATA_END, &b.0)?;
        // the summary: its own CRC runs from here through the footer's offset fields
        self.crc = crc32fast::Hasher::new();
        let summary_start = self.at;
        let mut groups: Vec<(u8, u64, u64)> = Vec::new();
        let mut group = |f: &mut Self, opcode: u8, bodies: &[Vec<u8>]| -> io::Result<()> {
            if bodies.is_empty() {
                return Ok(());
            }
            let start = f.at;
            for body in bodies {
                f.record(opcode, body)?;
            }
            groups.push((opcode, start, f.at - start));
            Ok(())
        };
        let schemas = std::mem::take(&mut self.schemas);
        group(&mut self, op::SCHEMA, &schemas)?;
        let channels = std::mem::take(&mut self.channels);
        group(&mut self, op::CHANNEL, &channels)?;
        let (start_ns, end_ns) = self.times.unwrap_or((0, 0));
        let mut st = Body::default();
        st.u64(self.messages)
            .u16(u16::try_from(schemas.len()).map_err(|_| too_large("the schema count"))?)
            .u32(channels.len() as u32)
            .u32(0)
            .u32(u32::try_from(self.metadata.len()).map_err(|_| too_large("the metadata count"))?)
            .u32(u32::try_from(self.chunks.len()).map_err(|_| too_large("the chunk count"))?)
            .u64(start_ns)
            .u64(end_ns);
        let mut counts = Body::default();
        for (i, n) in self.counts.iter().enumerate() {
            counts.u16(i as u16 + 1).u64(*n);
        }
        st.bytes32(&counts.0)?;
        group(&mut self, op::STATISTICS, &[st.0])?;
        let mut index = Vec::with_capacity(self.chunks.len());
        for c in &self.chunks {
            let mut b = Body::default();
            b.u64(c.start_ns).u64(c.end_ns).u64(c.offset).u64(c.length);
            b.u32(0).u64(0); // no message index offsets, no message indexes
            b.string("zstd")?.u64(c.compressed).u64(c.uncompressed);
            index.push(b.0);
        }
        group(&mut self, op::CHUNK_INDEX, &index)?;
        let mut meta = Vec::with_capacity(self.metadata.len());
        for (offset, length, name) in &self.metadata {
            let mut b = Body::default();
            b.u64(*offset).u64(*length).string(name)?;
            meta.push(b.0);
        }
        group(&mut self, op::METADATA_INDEX, &meta)?;
        let summary_offset_start = self.at;
        for (opcode, start, length) in groups {
            let mut b = Body::default();
            b.u8(opcode).u64(start).u64(length);
            self.record(op::SUMMARY_OFFSET, &b.0)?;
        }
        let mut footer = Body::default();
        footer.u8(op::FOOTER).u64(20).u64(summary_start).u64(summary_offset_start);
        self.raw(&footer.0)?;
        let summary_crc = self.crc.clone().finalize();
        self.raw(&summary_crc.to_le_bytes())?;
        self.raw(MAGIC)?;
        self.out.flush()
    }
}

/// A chunk back from the compressor thread: its records (for reuse), their CRC32 and the
/// compressed bytes, or the compressor's error.
struct Compressed {
    records: Vec<u8>,
    crc: u32,
    compressed: Vec<u8>,
}

/// The compressor thread of one file: it takes a chunk's records and gives back the chunk
/// compressed, so that zstd runs beside the simulation on a second core. It holds one chunk
/// at a time, so memory stays at three chunk buffers whatever the log's length.
struct Worker {
    to: Option<std::sync::mpsc::Sender<(Vec<u8>, Vec<u8>)>>,
    from: std::sync::mpsc::Receiver<io::Result<Compressed>>,
    thread: Option<std::thread::JoinHandle<()>>,
    /// Buffers back from the thread, for the next chunk: records, and compressed bytes.
    spare: Option<Vec<u8>>,
    spare_compressed: Vec<u8>,
}

impl Worker {
    fn start(zstd_level: i32, chunk_bytes: usize) -> io::Result<Worker> {
        let mut z = zstd::bulk::Compressor::new(zstd_level)?;
        let (to, jobs) = std::sync::mpsc::channel::<(Vec<u8>, Vec<u8>)>();
        let (done, from) = std::sync::mpsc::channel();
        let thread = std::thread::Builder::new().name("pneu-mcap-zstd".into()).spawn(move || {
            for (records, mut compressed) in jobs {
                compressed.clear();
                compressed.reserve(zstd::zstd_safe::compress_bound(records.len()));
                let r = z.compress_to_buffer(&records, &mut compressed).map(|_| Compressed {
                    crc: crc32fast::hash(&records),
                    records,
                    compressed,
                });
                if done.send(r).is_err() {
                    return;
                }
            }
        })?;
        let spare = Some(Vec::with_capacity(chunk_bytes + 4096));
        Ok(Worker { to: Some(to), from, thread: Some(thread), spare, spare_compressed: Vec::new() })
    }

    fn gone() -> io::Error {
        io::Error::other("MCAP: the compressor thread stopped")
    }

    fn send(&mut self, records: Vec<u8>) -> io::Result<()> {
        let out = std::mem::take(&mut self.spare_compressed);
        self.to.as_ref().ok_or_else(Self::gone)?.send((records, out)).map_err(|_| Self::gone())
    }

    fn receive(&mut self) -> io::Result<Compressed> {
        self.from.recv().map_err(|_| Self::gone())?
    }

    fn recycle(&mut self, mut done: Compressed) {
        done.records.clear();
        self.spare = Some(done.records);
        self.spare_compressed = done.compressed;
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        // closing the queue ends the thread's loop
        self.to = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file of two channels whose messages span many small chunks.
    fn file(chunk_bytes: usize, rows: u32) -> Vec<u8> {
        let mut out = std::io::Cursor::new(Vec::new());
        let mut f = McapFile::new(&mut out, "test", chunk_bytes, 1).unwrap();
        let a = f.add_schema("A", "jsonschema", b"{}").unwrap();
        let ca = f.add_channel(a, "/a", "json").unwrap();
        let cb = f.add_channel(a, "/b", "json").unwrap();
        f.write_metadata("m", &BTreeMap::from([("k".to_string(), "v".to_string())])).unwrap();
        for k in 0..rows {
            f.message(ca, k, u64::from(k) * 1000, format!("{{\"x\":{k}}}").as_bytes()).unwrap();
            f.message(cb, k, u64::from(k) * 1000 + 1, b"{}").unwrap();
        }
        assert!(f.message(3, 0, 0, b"{}").unwrap_err().to_string().contains("no channel 3"));
        f.finish().unwrap();
        out.into_inner()
    }

    #[test]
    fn the_mcap_reader_finds_every_message_in_order_and_a_summary_that_adds_up() {
        let bytes = file(200, 1000);
        let mut seen = Vec::new();
        for m in mcap::MessageStream::new(&bytes).unwrap() {
            let m = m.unwrap();
            seen.push((m.channel.topic.clone(), m.sequence, m.log_time));
        }
        assert_eq!(seen.len(), 2000);
        for (k, w) in seen.chunks(2).enumerate() {
            let k = k as u32;
            assert_eq!(w[0], ("/a".to_string(), k, u64::from(k) * 1000));
            assert_eq!(w[1], ("/b".to_string(), k, u64::from(k) * 1000 + 1));
        }
        let s = mcap::Summary::read(&bytes).unwrap().unwrap();
        let st = s.stats.unwrap();
        assert_eq!((st.message_count, st.channel_count, st.schema_count, st.metadata_count), (2000, 2, 1, 1));
        assert_eq!((st.message_start_time, st.message_end_time), (0, 999_001));
        assert_eq!(st.channel_message_counts, BTreeMap::from([(1, 1000), (2, 1000)]));
        // many chunks, each indexed where it is, covering its messages' times
        assert!(s.chunk_indexes.len() > 50 && st.chunk_count as usize == s.chunk_indexes.len());
        for c in &s.chunk_indexes {
            assert_eq!(bytes[c.chunk_start_offset as usize], op::CHUNK);
            assert!(c.message_start_time <= c.message_end_time);
        }
        assert_eq!(s.metadata_indexes.len(), 1);
        let m = &s.metadata_indexes[0];
        assert_eq!(bytes[m.offset as usize], op::METADATA);
        assert_eq!(&bytes[bytes.len() - 8..], MAGIC);
        // the CRCs: the data section's (through the record before Data End) and the summary's
        // (from its start through the footer's offset fields)
        let u64_at = |i: usize| u64::from_le_bytes(bytes[i..i + 8].try_into().unwrap()) as usize;
        let u32_at = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().unwrap());
        let footer = bytes.len() - 8 - 29;
        assert_eq!(bytes[footer], op::FOOTER);
        let summary_start = u64_at(footer + 9);
        assert_eq!(u32_at(footer + 25), crc32fast::hash(&bytes[summary_start..footer + 25]));
        let data_end = summary_start - 13;
        assert_eq!(bytes[data_end], op::DATA_END);
        assert_eq!(u32_at(data_end + 9), crc32fast::hash(&bytes[..data_end]));
    }

    #[test]
    fn the_same_messages_give_the_same_bytes_and_an_empty_file_reads() {
        // the same messages give the same file, chunk for chunk
        assert_eq!(file(200, 300), file(200, 300));
        let empty = file(1 << 20, 0);
        assert_eq!(mcap::MessageStream::new(&empty).unwrap().count(), 0);
        assert_eq!(mcap::Summary::read(&empty).unwrap().unwrap().stats.unwrap().message_count, 0);
    }
}
