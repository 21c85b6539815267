//! The tolerant walk over a file's top-level records, for files the strict one (`scan`)
//! refuses: a damaged record is skipped by searching forward for the next record that parses
//! exactly (a chunk's fields must add up to its length, a metadata record's map must fill
//! it), a cut record ends the walk at the last whole one, and a bad data-section CRC, a
//! missing or damaged summary or footer are noted rather than fatal. What is skipped is
//! reported (`Damage`); the chunks it keeps are still checked one by one by the reader.

use super::RecordError;
use super::damage::Damage;
use super::scan::{
    Cur, MAGIC, OP_CHANNEL, OP_CHUNK, OP_DATA_END, OP_FOOTER, OP_HEADER, OP_MESSAGE, OP_METADATA,
    OP_SCHEMA, Rec, Tail,
};

const OP_MESSAGE_INDEX: u8 = 0x07;
/// Bytes of the footer record and the closing magic.
const FOOTER_LEN: usize = 1 + 8 + 20 + 8;

/// What the tolerant walk found.
pub struct Scanned<'a> {
    /// The data section's records, in file order (Data End included).
    pub recs: Vec<Rec<'a>>,
    /// The summary section's records that parse (schemas and channels are used when the
    /// data section lost its own).
    pub summary: Vec<Rec<'a>>,
    pub tail: Tail,
    pub damage: Vec<Damage>,
    /// The data section's CRC (when the file has one) does not match its bytes.
    pub data_crc_bad: bool,
}

/// Does `body` parse exactly as a record `op` (nothing missing, nothing left over)?
fn plausible(op: u8, body: &[u8], in_summary: bool) -> bool {
    let mut c = Cur::new(body);
    let ok = match op {
        OP_HEADER => c.string("").and_then(|_| c.string("")).is_ok(),
        OP_FOOTER => return in_summary && body.len() == 20,
        OP_SCHEMA => (|| {
            c.u16("")?;
            c.string("")?;
            c.string("")?;
            let n = c.u32("")?;
            c.take(n as u64, "").map(|_| ())
        })()
        .is_ok(),
        OP_CHANNEL => (|| {
            c.u16("")?;
            c.u16("")?;
            c.string("")?;
            c.string("")?;
            c.map("").map(|_| ())
        })()
        .is_ok(),
        OP_MESSAGE => return body.len() >= 22,
        OP_CHUNK => (|| {
            c.take(28, "")?;
            c.string("")?;
            let n = c.u64("")?;
            c.take(n, "").map(|_| ())
        })()
        .is_ok(),
        OP_MESSAGE_INDEX => (|| {
            c.u16("")?;
            let n = c.u32("")?;
            if n % 16 != 0 {
                return Err(RecordError::corrupt(""));
            }
            c.take(n as u64, "").map(|_| ())
        })()
        .is_ok(),
        OP_METADATA => (|| {
            c.string("")?;
            c.map("").map(|_| ())
        })()
        .is_ok(),
        OP_DATA_END => return body.len() == 4,
        // Chunk index, attachment (index), statistics, metadata index, summary offset, and
        // the opcodes the spec leaves to applications: their length fitting is all we ask.
        0x08..=0x0B | 0x0D | 0x0E | 0x80..=0xFF => return true,
        _ => return false,
    };
    ok && c.rest().is_empty()
}

/// The record at `pos`, when its header and body are there and it parses.
fn record_at(file: &[u8], pos: usize, in_summary: bool) -> Option<(u8, &[u8])> {
    let head = file.get(pos..pos.checked_add(9)?)?;
    let len = usize::try_from(u64::from_le_bytes(head[1..9].try_into().ok()?)).ok()?;
    let body = file.get(pos + 9..(pos + 9).checked_add(len)?)?;
    plausible(head[0], body, in_summary).then_some((head[0], body))
}

/// The next offset ≥ `from` where a record this walk can trust starts: a chunk or a metadata
/// record that parses exactly, or a Data End followed by the end of the file or by a
/// summary record. The opcode byte filters cheaply; the exact parse makes a false start
/// in compressed bytes vanishingly unlikely (and a chunk is then checked by its CRC).
fn resync(file: &[u8], from: usize) -> Option<usize> {
    (from..file.len().saturating_sub(8)).find(|&q| match file[q] {
        OP_CHUNK | OP_METADATA => record_at(file, q, false).is_some(),
        OP_DATA_END => record_at(file, q, false).is_some_and(|_| {
            let next = q + 13;
            next == file.len() || record_at(file, next, true).is_some()
        }),
        _ => false,
    })
}

/// Walk the file keeping every record that is whole and parses.
pub fn scan<'a>(
    file: &'a [u8],
    prefix_crc: &dyn Fn(usize) -> Result<u32, RecordError>,
) -> Result<Scanned<'a>, RecordError> {
    if file.len() < MAGIC.len() || &file[..8] != MAGIC {
        return Err(RecordError::corrupt(
            "not an mcap file (bad magic at the start)",
        ));
    }
    let mut s = Scanned {
        recs: Vec::new(),
        summary: Vec::new(),
        tail: Tail::Cut,
        damage: Vec::new(),
        data_crc_bad: false,
    };
    let mut pos = 8usize;
    let mut in_summary = false;
    loop {
        let left = file.len() - pos;
        if left == 0 {
            if in_summary {
                s.damage.push(Damage::note(
                    pos,
                    0,
                    "the file ends inside its summary section (no footer): the data \
                     section is complete",
                ));
            }
            return Ok(s);
        }
        let op = file[pos];
        if left >= 9 && !in_summary && op == OP_CHUNK && file[pos + 1..pos + 9] == [0xff; 8] {
            // The writer's placeholder for a chunk it never closed: a killed run.
            s.tail = Tail::OpenChunk;
            return Ok(s);
        }
        let Some((op, body)) = record_at(file, pos, in_summary) else {
            if in_summary {
                return Ok(summary_damaged(file, pos, s));
            }
            let claims = file
                .get(pos + 1..pos + 9)
                .map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes")));
            match resync(file, pos + 1) {
                Some(next) => {
                    s.damage.push(Damage::lost(
                        pos,
                        next - pos,
                        format!("unreadable bytes ({} that does not parse)", op_name(op)),
                    ));
                    pos = next;
                    continue;
                }
                None => {
                    let what = match claims {
                        Some(n) if n > (left - 9) as u64 => format!(
                            "the file is cut inside {} ({} of its {n} bytes are there)",
                            op_name(op),
                            left - 9
                        ),
                        Some(_) => "unreadable bytes up to the end of the file".to_string(),
                        None => "the file is cut inside a record's header".to_string(),
                    };
                    s.damage.push(Damage::lost(pos, left, what));
                    return Ok(s);
                }
            }
        };
        let next = pos + 9 + body.len();
        let rec = Rec {
            op,
            offset: pos,
            body,
        };
        match op {
            OP_DATA_END if !in_summary => {
                let crc = u32::from_le_bytes(body.try_into().expect("4 bytes"));
                s.data_crc_bad = crc != 0 && crc != prefix_crc(pos)?;
                s.recs.push(rec);
                in_summary = true;
            }
            OP_FOOTER => {
                s.tail = Tail::Finished;
                let summary_from = s.recs.last().map_or(pos, |r| r.offset + 13);
                let mut c = Cur::new(body);
                let _ = (c.u64(""), c.u64(""));
                let crc = c.u32("").unwrap_or(0);
                if crc != 0 && crc != crc32fast::hash(&file[summary_from..pos + 9 + 16]) {
                    s.damage.push(Damage::note(
                        summary_from,
                        pos - summary_from,
                        "the summary section fails its crc (it only repeats the data section)",
                    ));
                }
                let tail = &file[next..];
                if tail.len() < 8 || &tail[..8] != MAGIC {
                    // Cut (or damaged) in its last bytes: not a file the writer finished.
                    s.tail = Tail::Cut;
                    s.damage.push(Damage::note(
                        next,
                        tail.len(),
                        "the closing magic is missing",
                    ));
                } else if tail.len() > 8 {
                    s.damage.push(Damage::note(
                        next + 8,
                        tail.len() - 8,
                        "stray bytes after the closing magic (another writer's?)",
                    ));
                }
                return Ok(s);
            }
            _ if in_summary => s.summary.push(rec),
            _ => s.recs.push(rec),
        }
        pos = next;
    }
}

/// A summary record at `pos` does not parse: note it and find the footer at the end.
fn summary_damaged<'a>(file: &[u8], pos: usize, mut s: Scanned<'a>) -> Scanned<'a> {
    let foot = file.len().checked_sub(FOOTER_LEN).filter(|&f| f >= pos);
    let finished = foot.is_some_and(|f| file[f] == OP_FOOTER && &file[f + 29..] == MAGIC);
    let end = if finished {
        file.len() - FOOTER_LEN
    } else {
        file.len()
    };
    s.damage.push(Damage::note(
        pos,
        end - pos,
        if finished {
            "the summary section is damaged (it only repeats the data section)"
        } else {
            "the summary section is damaged or cut and there is no footer (the data section \
             is complete)"
        },
    ));
    s.tail = if finished { Tail::Finished } else { Tail::Cut };
    s
}

/// A record kind in words.
fn op_name(op: u8) -> String {
    match op {
        OP_CHUNK => "a chunk".into(),
        OP_METADATA => "a metadata record".into(),
        OP_MESSAGE => "a message".into(),
        OP_SCHEMA | OP_CHANNEL => "a schema or channel record".into(),
        OP_DATA_END => "the data end record".into(),
        _ => format!("a record (opcode 0x{op:02x})"),
    }
}
