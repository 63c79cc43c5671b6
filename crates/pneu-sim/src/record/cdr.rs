//! The binary message encoding of pneu's MCAP logs on request (`mcap-cdr`): a ROS 2 message
//! definition (`ros2msg` schema) of `float64` fields per channel, and each message in CDR,
//! the ROS 2 wire format. Foxglove and the ROS 2 tools read it as they read a `rosbag2`
//! recording; the `mcap-ros2-support` Python package decodes it without ROS.
//!
//! A message is the 4-byte encapsulation header `00 01 00 00` (plain CDR, little-endian)
//! followed by one IEEE 754 double per field, in the schema's order: `8*n + 4` bytes, with no
//! padding, since every field is 8 bytes and aligned to 8 from the end of the header. A value
//! that is not finite stays what it was (JSON has no NaN and writes `null`).
//!
//! The writer ([`super::mcap::McapCdr`]) and the log reader
//! ([`crate::identify::log::Log::from_mcap_bytes`]) share this file, so the layout is written
//! down once.

/// The MCAP schema encoding of the channels: a ROS 2 message definition.
pub const SCHEMA_ENCODING: &str = "ros2msg";
/// The MCAP message encoding of the channels.
pub const MESSAGE_ENCODING: &str = "cdr";
/// Encapsulation header: representation `CDR_LE` (0x0001), options 0.
const HEADER_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];
/// The same, big-endian (`CDR_BE`), which the reader also accepts.
const HEADER_BE: [u8; 4] = [0x00, 0x00, 0x00, 0x00];

/// The ROS 2 type name of a signal group's message: `pneu/msg/Measurement` for the group
/// `measurement` (a package, `msg`, and the group in CamelCase).
pub fn schema_name(group: &str) -> String {
    let camel: String = group
        .split('_')
        .map(|w| {
            let mut c = w.chars();
            c.next().map(|f| f.to_ascii_uppercase().to_string() + c.as_str()).unwrap_or_default()
        })
        .collect();
    format!("pneu/msg/{camel}")
}

/// The message definition of `fields` (name, unit): a `float64` line per field, its unit in
/// the line's comment (`float64 position_m  # m`).
pub fn schema(fields: &[(&str, &str)]) -> String {
    let mut s = String::new();
    for (name, unit) in fields {
        s.push_str("float64 ");
        s.push_str(name);
        if !unit.is_empty() {
            s.push_str("  # ");
            s.push_str(unit);
        }
        s.push('\n');
    }
    s
}

/// Clears `buf` and writes the message of `values` (one per field, in the schema's order).
#[inline]
pub fn encode(values: impl Iterator<Item = f64>, buf: &mut Vec<u8>) {
    buf.clear();
    buf.extend_from_slice(&HEADER_LE);
    for v in values {
        buf.extend_from_slice(&v.to_le_bytes());
    }
}

/// The field names of a message definition whose fields are all `float64` (comments, blank
/// lines and constants such as `float64 G=9.81` skipped). Any other field type, or an
/// array, is an error that names the field: pneu reads numbers only.
pub fn fields(schema: &str) -> Result<Vec<String>, String> {
    let mut out = Vec::new();
    for line in schema.lines() {
        // a line of `=` starts the definitions of nested types, which float64 fields never use
        if line.starts_with("====") {
            break;
        }
        let body = line.split('#').next().unwrap_or("").trim();
        if body.is_empty() {
            continue;
        }
        let mut words = body.split_whitespace();
        let (Some(ty), Some(name)) = (words.next(), words.next()) else {
            return Err(format!("schema line {body:?} is not `type name`"));
        };
        if name.contains('=') || words.next().is_some_and(|w| w.starts_with('=')) {
            continue; // a constant, not in the message's bytes
        }
        if ty != "float64" {
            return Err(format!("field {name} is {ty}; pneu reads CDR channels of float64 fields"));
        }
        out.push(name.to_string());
    }
    Ok(out)
}

/// The `n` values of a message of `n` float64 fields. An error, never a panic, unless the
/// message is a CDR encapsulation header followed by exactly `8*n` bytes.
pub fn decode(data: &[u8], n: usize) -> Result<impl Iterator<Item = f64> + '_, String> {
    let (head, body) = data.split_at_checked(4).ok_or("shorter than its CDR header")?;
    let little = match head {
        h if h == HEADER_LE => true,
        h if h == HEADER_BE => false,
        h => return Err(format!("CDR header {h:02x?} is not plain CDR (00 01 00 00 or 00 00 00 00)")),
    };
    if Some(body.len()) != n.checked_mul(8) {
        return Err(format!("{} bytes after the header for {n} float64 fields ({} expected)", body.len(), 8 * n));
    }
    Ok(body.chunks_exact(8).map(move |b| {
        let b: [u8; 8] = [b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]];
        if little { f64::from_le_bytes(b) } else { f64::from_be_bytes(b) }
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_message_round_trips_bit_for_bit_with_its_layout() {
        let v = [1.5, -0.0, f64::NAN, f64::INFINITY, 3e-300];
        let mut buf = Vec::new();
        encode(v.iter().copied(), &mut buf);
        assert_eq!(buf.len(), 4 + 8 * v.len());
        assert_eq!(&buf[..4], &[0, 1, 0, 0]);
        assert_eq!(&buf[4..12], &1.5f64.to_le_bytes());
        let back: Vec<f64> = decode(&buf, v.len()).unwrap().collect();
        assert!(back.iter().zip(&v).all(|(a, b)| a.to_bits() == b.to_bits()));
    }

    #[test]
    fn big_endian_reads_and_bad_messages_are_errors() {
        let mut be = vec![0, 0, 0, 0];
        be.extend_from_slice(&2.25f64.to_be_bytes());
        assert_eq!(decode(&be, 1).unwrap().collect::<Vec<_>>(), [2.25]);
        assert!(decode(&be, 2).err().unwrap().contains("16 expected"));
        assert!(decode(&[0, 1], 0).err().unwrap().contains("header"));
        assert!(decode(&[0, 7, 0, 0], 0).err().unwrap().contains("plain CDR"));
        assert!(decode(&[0, 1, 0, 0], usize::MAX).is_err());
    }

    #[test]
    fn schema_names_fields_units_and_refuses_other_types() {
        assert_eq!(schema_name("measurement"), "pneu/msg/Measurement");
        assert_eq!(schema_name("air_p"), "pneu/msg/AirP");
        let s = schema(&[("position_m", "m"), ("fault", "")]);
        assert_eq!(s, "float64 position_m  # m\nfloat64 fault\n");
        assert_eq!(fields(&s).unwrap(), ["position_m", "fault"]);
        let with_constant = "# a header\nfloat64 G=9.81\nfloat64 X = 1.0\n\nfloat64 y  # m\n";
        assert_eq!(fields(with_constant).unwrap(), ["y"]);
        assert!(fields("int32 count\n").unwrap_err().contains("count is int32"));
        assert!(fields("float64[3] xyz\n").unwrap_err().contains("xyz"));
        assert!(fields("float64\n").unwrap_err().contains("type name"));
    }
}
