//! Frames: `0xA5`, a sequence number (u16 LE), a payload length (u16 LE), the payload, and a
//! CRC-16/CCITT-FALSE (u16 LE) over the sequence number, the length and the payload. A frame
//! that fails its CRC, is longer than [`MAX_PAYLOAD`] or arrives out of sequence is an error
//! the receiver reports; nothing is repaired.

/// Start of a frame.
pub const MAGIC: u8 = 0xA5;
/// The largest payload (bytes): an [`crate::message::ToTarget::InitServo`] with a table of up
/// to 512 floats fits.
pub const MAX_PAYLOAD: usize = 2304;
/// Header bytes (magic, sequence number, length).
pub const HEADER: usize = 5;
/// The largest frame.
pub const MAX_FRAME: usize = HEADER + MAX_PAYLOAD + 2;

/// What can be wrong with a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameError {
    /// The payload does not fit [`MAX_PAYLOAD`] (its length).
    TooLong(usize),
    /// The CRC differs: `(received, computed)`.
    Crc(u16, u16),
}

/// CRC-16/CCITT-FALSE (polynomial 0x1021, initial 0xFFFF).
pub fn crc16(bytes: &[u8]) -> u16 {
    let mut c: u16 = 0xFFFF;
    for &b in bytes {
        c ^= u16::from(b) << 8;
        for _ in 0..8 {
            c = if c & 0x8000 != 0 { (c << 1) ^ 0x1021 } else { c << 1 };
        }
    }
    c
}

/// Writes a frame around `payload` (already in `buf[HEADER..HEADER + len]`) and returns the
/// whole frame.
pub fn seal(buf: &mut [u8], seq: u16, len: usize) -> Result<&[u8], FrameError> {
    if len > MAX_PAYLOAD || buf.len() < HEADER + len + 2 {
        return Err(FrameError::TooLong(len));
    }
    buf[0] = MAGIC;
    buf[1..3].copy_from_slice(&seq.to_le_bytes());
    buf[3..5].copy_from_slice(&(len as u16).to_le_bytes());
    let crc = crc16(&buf[1..HEADER + len]);
    buf[HEADER + len..HEADER + len + 2].copy_from_slice(&crc.to_le_bytes());
    Ok(&buf[..HEADER + len + 2])
}

/// Reassembles frames from a byte stream, one byte at a time (a UART) or in chunks.
pub struct Decoder {
    buf: [u8; MAX_FRAME],
    len: usize,
}

impl Default for Decoder {
    fn default() -> Self {
        Decoder { buf: [0; MAX_FRAME], len: 0 }
    }
}

impl Decoder {
    /// Takes one byte; returns `Some(Ok(seq))` when a whole frame has arrived (its payload is
    /// [`Decoder::payload`] until the next push), `Some(Err(..))` for a bad one.
    pub fn push(&mut self, b: u8) -> Option<Result<u16, FrameError>> {
        if self.len == 0 && b != MAGIC {
            return None; // between frames: skip
        }
        if self.len >= MAX_FRAME {
            self.len = 0;
            return Some(Err(FrameError::TooLong(MAX_FRAME)));
        }
        self.buf[self.len] = b;
        self.len += 1;
        if self.len < HEADER {
            return None;
        }
        let n = usize::from(u16::from_le_bytes([self.buf[3], self.buf[4]]));
        if n > MAX_PAYLOAD {
            self.len = 0;
            return Some(Err(FrameError::TooLong(n)));
        }
        if self.len < HEADER + n + 2 {
            return None;
        }
        let got = u16::from_le_bytes([self.buf[HEADER + n], self.buf[HEADER + n + 1]]);
        let want = crc16(&self.buf[1..HEADER + n]);
        let seq = u16::from_le_bytes([self.buf[1], self.buf[2]]);
        self.len = 0;
        Some(if got == want { Ok(seq) } else { Err(FrameError::Crc(got, want)) })
    }

    /// The payload of the frame [`Decoder::push`] last completed.
    pub fn payload(&self) -> &[u8] {
        let n = usize::from(u16::from_le_bytes([self.buf[3], self.buf[4]]));
        &self.buf[HEADER..HEADER + n.min(MAX_PAYLOAD)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(seq: u16, payload: &[u8]) -> ([u8; MAX_FRAME], usize) {
        let mut buf = [0u8; MAX_FRAME];
        buf[HEADER..HEADER + payload.len()].copy_from_slice(payload);
        let n = seal(&mut buf, seq, payload.len()).unwrap().len();
        (buf, n)
    }

    #[test]
    fn frames_round_trip_through_noise() {
        let (f, n) = frame(7, b"hello");
        let mut d = Decoder::default();
        let mut done = None;
        for &b in [0x00, 0x13].iter().chain(&f[..n]) {
            if let Some(r) = d.push(b) {
                done = Some(r);
            }
        }
        assert_eq!(done, Some(Ok(7)));
        assert_eq!(d.payload(), b"hello");
        assert_eq!(crc16(b"123456789"), 0x29B1); // the CRC's check value
    }

    #[test]
    fn a_flipped_bit_or_a_huge_length_is_reported() {
        let (mut f, n) = frame(1, b"abc");
        f[6] ^= 0x10;
        let mut d = Decoder::default();
        let r = f[..n].iter().find_map(|&b| d.push(b));
        assert!(matches!(r, Some(Err(FrameError::Crc(_, _)))));
        let mut d = Decoder::default();
        let r = [MAGIC, 0, 0, 0xFF, 0xFF].iter().find_map(|&b| d.push(b));
        assert_eq!(r, Some(Err(FrameError::TooLong(0xFFFF))));
    }
}
