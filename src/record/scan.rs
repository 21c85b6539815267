//! A bounds-checked MCAP parser for our own files: every length is checked against what is
//! there, every CRC the writer computed is verified before a record is believed, and a file
//! cut off by SIGKILL (an unfinished chunk, no footer) is told apart from a truncated one.

use super::RecordError;

pub const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";
pub const OP_HEADER: u8 = 0x01;
pub const OP_FOOTER: u8 = 0x02;
pub const OP_SCHEMA: u8 = 0x03;
pub const OP_CHANNEL: u8 = 0x04;
pub const OP_MESSAGE: u8 = 0x05;
pub const OP_CHUNK: u8 = 0x06;
pub const OP_METADATA: u8 = 0x0C;
pub const OP_DATA_END: u8 = 0x0F;
/// No chunk of ours decompresses to more than this; a larger claim is corruption.
const MAX_CHUNK: u64 = 256 << 20;

/// Little-endian reads from a slice, failing (never panicking) past its end.
pub struct Cur<'a> {
    b: &'a [u8],
    pos: usize,
}

impl<'a> Cur<'a> {
    pub fn new(b: &'a [u8]) -> Self {
        Cur { b, pos: 0 }
    }
    pub fn rest(&self) -> &'a [u8] {
        &self.b[self.pos..]
    }
    pub fn take(&mut self, n: u64, what: &str) -> Result<&'a [u8], RecordError> {
        let left = (self.b.len() - self.pos) as u64;
        if n > left {
            return Err(RecordError::corrupt(format!(
                "{what} claims {n} bytes but only {left} remain"
            )));
        }
        let s = &self.b[self.pos..self.pos + n as usize];
        self.pos += n as usize;
        Ok(s)
    }
    fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N], RecordError> {
        Ok(self
            .take(N as u64, what)?
            .try_into()
            .expect("length checked"))
    }
    pub fn u16(&mut self, what: &str) -> Result<u16, RecordError> {
        Ok(u16::from_le_bytes(self.array(what)?))
    }
    pub fn u32(&mut self, what: &str) -> Result<u32, RecordError> {
        Ok(u32::from_le_bytes(self.array(what)?))
    }
    pub fn u64(&mut self, what: &str) -> Result<u64, RecordError> {
        Ok(u64::from_le_bytes(self.array(what)?))
    }
    pub fn string(&mut self, what: &str) -> Result<&'a str, RecordError> {
        let n = self.u32(what)?;
        std::str::from_utf8(self.take(n as u64, what)?)
            .map_err(|_| RecordError::corrupt(format!("{what} is not valid utf-8")))
    }
    pub fn map(&mut self, what: &str) -> Result<Vec<(String, String)>, RecordError> {
        let n = self.u32(what)?;
        let mut inner = Cur::new(self.take(n as u64, what)?);
        let mut out = Vec::new();
        while !inner.rest().is_empty() {
            let k = inner.string(what)?.to_string();
            let v = inner.string(what)?.to_string();
            out.push((k, v));
        }
        Ok(out)
    }
}

/// A record as laid out in the file: opcode, where it starts, its body.
#[derive(Clone, Copy, Debug)]
pub struct Rec<'a> {
    pub op: u8,
    pub offset: usize,
    pub body: &'a [u8],
}

/// How the file ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Tail {
    /// Footer and closing magic: the writer finished the file.
    Finished,
    /// Stopped between records (no footer): a killed writer after a flush.
    Cut,
    /// Stopped inside a chunk the writer had not closed: a killed writer mid-chunk.
    OpenChunk,
}

/// The top-level records of a file (chunks still compressed), CRCs of the data and
/// summary sections checked.
pub fn top_level(file: &[u8]) -> Result<(Vec<Rec<'_>>, Tail), RecordError> {
    top_level_with(file, &|end| Ok(crc32fast::hash(&file[..end])))
}

/// `top_level`, with the CRC of the file's first `end` bytes from `prefix_crc` (which a
/// loader that read the file in blocks has at hand: see `load`).
pub fn top_level_with<'a>(
    file: &'a [u8],
    prefix_crc: &dyn Fn(usize) -> Result<u32, RecordError>,
) -> Result<(Vec<Rec<'a>>, Tail), RecordError> {
    if file.len() < MAGIC.len() || &file[..8] != MAGIC {
        return Err(RecordError::corrupt(
            "not an mcap file (bad magic at the start)",
        ));
    }
    let mut recs = Vec::new();
    let mut pos = 8usize;
    let mut data_end: Option<(usize, usize)> = None;
    loop {
        let left = file.len() - pos;
        if left == 0 {
            if data_end.is_some() {
                return Err(RecordError::truncated(
                    pos,
                    "the summary section is incomplete",
                ));
            }
            return Ok((recs, Tail::Cut));
        }
        if left < 9 {
            return Err(RecordError::truncated(pos, "a record header is cut short"));
        }
        let op = file[pos];
        let len = u64::from_le_bytes(file[pos + 1..pos + 9].try_into().expect("8 bytes"));
        if op == OP_CHUNK && len == u64::MAX && data_end.is_none() {
            // The writer puts this placeholder in front of a chunk until it closes it.
            return Ok((recs, Tail::OpenChunk));
        }
        if len > (left - 9) as u64 {
            return Err(RecordError::truncated(
                pos,
                &format!("record 0x{op:02x} claims {len} bytes, {} remain", left - 9),
            ));
        }
        let body = &file[pos + 9..pos + 9 + len as usize];
        let next = pos + 9 + len as usize;
        match op {
            OP_DATA_END => {
                let crc = Cur::new(body).u32("data end crc")?;
                if crc != 0 && crc != prefix_crc(pos)? {
                    return Err(RecordError::corrupt(
                        "data section crc mismatch: the file is damaged",
                    ));
                }
                data_end = Some((pos, next));
            }
            OP_FOOTER => {
                let Some((_, summary_from)) = data_end else {
                    return Err(RecordError::corrupt(format!(
                        "footer at byte {pos} before the data end record"
                    )));
                };
                let mut c = Cur::new(body);
                c.u64("footer")?;
                c.u64("footer")?;
                let crc = c.u32("footer crc")?;
                if crc != 0 && crc != crc32fast::hash(&file[summary_from..pos + 9 + 16]) {
                    return Err(RecordError::corrupt(
                        "summary section crc mismatch: the file is damaged",
                    ));
                }
                let tail = &file[next..];
                if tail.len() < 8 || &tail[..8] != MAGIC {
                    return Err(RecordError::truncated(next, "the closing magic is missing"));
                }
                if tail.len() > 8 {
                    return Err(RecordError::corrupt(format!(
                        "{} stray bytes after the closing magic",
                        tail.len() - 8
                    )));
                }
                recs.push(Rec {
                    op,
                    offset: pos,
                    body,
                });
                return Ok((recs, Tail::Finished));
            }
            _ => {}
        }
        recs.push(Rec {
            op,
            offset: pos,
            body,
        });
        pos = next;
    }
}

/// A chunk's records, decompressed and CRC-checked before anything in it is used.
pub fn chunk_records(body: &[u8], offset: usize) -> Result<Vec<u8>, RecordError> {
    let mut out = Vec::new();
    let mut z = zstd::bulk::Decompressor::new()
        .map_err(|e| RecordError::corrupt(format!("cannot start zstd: {e}")))?;
    inflate_chunk(body, offset, &mut out, &mut z)?;
    Ok(out)
}

/// `chunk_records` into `out` (its allocation reused), with a reused zstd context.
pub fn inflate_chunk(
    body: &[u8],
    offset: usize,
    out: &mut Vec<u8>,
    z: &mut zstd::bulk::Decompressor<'static>,
) -> Result<(), RecordError> {
    let mut c = Cur::new(body);
    c.u64("chunk start time")?;
    c.u64("chunk end time")?;
    let size = c.u64("chunk size")?;
    let crc = c.u32("chunk crc")?;
    let compression = c.string("chunk compression")?;
    let n = c.u64("chunk records")?;
    let data = c.take(n, "chunk records")?;
    if size > MAX_CHUNK {
        return Err(RecordError::corrupt(format!(
            "chunk at byte {offset} claims {size} uncompressed bytes"
        )));
    }
    out.clear();
    match compression {
        "" => out.extend_from_slice(data),
        "zstd" => {
            out.reserve(size as usize);
            z.decompress_to_buffer(data, out).map_err(|e| {
                RecordError::corrupt(format!("chunk at byte {offset} does not decompress: {e}"))
            })?;
        }
        "lz4" => {
            // The LZ4 frame format (what MCAP's lz4 means), bounded to the size it claims.
            use std::io::Read;
            out.reserve(size as usize);
            lz4_flex::frame::FrameDecoder::new(data)
                .take(size + 1)
                .read_to_end(out)
                .map_err(|e| {
                    RecordError::corrupt(format!(
                        "chunk at byte {offset} does not decompress (lz4): {e}"
                    ))
                })?;
        }
        other => {
            return Err(RecordError::corrupt(format!(
                "chunk at byte {offset} uses unsupported compression `{other}` (zstd, lz4 \
                 or none are read)"
            )));
        }
    }
    if out.len() as u64 != size {
        return Err(RecordError::corrupt(format!(
            "chunk at byte {offset} decompresses to {} bytes, not {size}",
            out.len()
        )));
    }
    if crc != 0 && crc != crc32fast::hash(out) {
        return Err(RecordError::corrupt(format!(
            "chunk at byte {offset} fails its crc: the file is damaged"
        )));
    }
    Ok(())
}

/// The records packed inside a decompressed chunk.
pub fn inner_records(buf: &[u8]) -> impl Iterator<Item = Result<(u8, &[u8]), RecordError>> {
    let mut c = Cur::new(buf);
    std::iter::from_fn(move || {
        if c.rest().is_empty() {
            return None;
        }
        let r = (|| {
            let op = c.take(1, "record opcode")?[0];
            let len = c.u64("record length")?;
            Ok((op, c.take(len, "record")?))
        })();
        if r.is_err() {
            c = Cur::new(&[]);
        }
        Some(r)
    })
}

pub struct Schema<'a> {
    pub id: u16,
    pub name: &'a str,
    pub encoding: &'a str,
}

pub fn schema(body: &[u8]) -> Result<Schema<'_>, RecordError> {
    let mut c = Cur::new(body);
    Ok(Schema {
        id: c.u16("schema id")?,
        name: c.string("schema name")?,
        encoding: c.string("schema encoding")?,
    })
}

pub struct Channel<'a> {
    pub id: u16,
    pub schema_id: u16,
    pub topic: &'a str,
    pub encoding: &'a str,
}

pub fn channel(body: &[u8]) -> Result<Channel<'_>, RecordError> {
    let mut c = Cur::new(body);
    Ok(Channel {
        id: c.u16("channel id")?,
        schema_id: c.u16("channel schema")?,
        topic: c.string("channel topic")?,
        encoding: c.string("channel encoding")?,
    })
}

/// (channel id, log time, payload).
pub fn message(body: &[u8]) -> Result<(u16, u64, &[u8]), RecordError> {
    let mut c = Cur::new(body);
    let ch = c.u16("message channel")?;
    c.u32("message sequence")?;
    let log_time = c.u64("message time")?;
    c.u64("message time")?;
    Ok((ch, log_time, c.rest()))
}

/// A metadata record: its name and key/value pairs.
pub type MetadataRecord<'a> = (&'a str, Vec<(String, String)>);

pub fn metadata(body: &[u8]) -> Result<MetadataRecord<'_>, RecordError> {
    let mut c = Cur::new(body);
    Ok((c.string("metadata name")?, c.map("metadata")?))
}
