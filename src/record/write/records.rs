//! The bytes of MCAP records the writer builds (a Message record in place, strings,
//! Metadata), apart from the chunk bookkeeping that uses them.

use crate::record::scan::{OP_MESSAGE, OP_METADATA};
use std::collections::BTreeMap;

/// Bytes before a message's data: opcode, record length, channel, sequence, log and publish time.
pub(super) const MESSAGE_HEAD: usize = 1 + 8 + 2 + 4 + 8 + 8;
/// Room past the chunk size so the message that crosses it still fits the buffer.
pub(super) const CHUNK_SLACK: usize = 4096;

pub(super) fn put_str(b: &mut Vec<u8>, s: &str) {
    b.extend_from_slice(&(s.len() as u32).to_le_bytes());
    b.extend_from_slice(s.as_bytes());
}

/// One Message record into `rec` (its header, then the data `encode` writes into the rest
/// and measures; publish time = log time); returns the record's length.
#[inline(always)]
pub(super) fn put_message(
    rec: &mut [u8],
    channel: u16,
    sequence: u32,
    log_time: u64,
    encode: impl FnOnce(&mut [u8]) -> usize,
) -> usize {
    let (head, data) = rec.split_at_mut(MESSAGE_HEAD);
    let n = encode(data);
    let head: &mut [u8; MESSAGE_HEAD] = head.try_into().expect("split at MESSAGE_HEAD");
    head[0] = OP_MESSAGE;
    head[1..9].copy_from_slice(&((MESSAGE_HEAD - 9 + n) as u64).to_le_bytes());
    head[9..11].copy_from_slice(&channel.to_le_bytes());
    head[11..15].copy_from_slice(&sequence.to_le_bytes());
    head[15..23].copy_from_slice(&log_time.to_le_bytes());
    head[23..31].copy_from_slice(&log_time.to_le_bytes());
    MESSAGE_HEAD + n
}

pub(super) fn record(op: u8, body: &[u8]) -> Vec<u8> {
    let mut r = Vec::with_capacity(body.len() + 9);
    r.push(op);
    r.extend_from_slice(&(body.len() as u64).to_le_bytes());
    r.extend_from_slice(body);
    r
}

/// A Metadata record.
pub(super) fn metadata_record(name: &str, map: &BTreeMap<String, String>) -> Vec<u8> {
    let mut b = Vec::new();
    put_str(&mut b, name);
    let mut m = Vec::new();
    for (k, v) in map {
        put_str(&mut m, k);
        put_str(&mut m, v);
    }
    b.extend_from_slice(&(m.len() as u32).to_le_bytes());
    b.extend(m);
    record(OP_METADATA, &b)
}
