//! Loading a recording into memory: the file read in blocks on all cores, each block's CRC
//! taken while it is still in cache, so checking the data section's CRC afterwards is a
//! combination of block CRCs instead of a second, serial pass over a file of 100+ MB.
//! A finished file with a frame index loads sparsely: everything but the bodies of its frame
//! chunks, which stay on disk (read later, chunk by chunk, by whoever streams them); its
//! data-section CRC is then taken by streaming the file through small buffers.

use rayon::prelude::*;
use std::fs::File;
use std::os::unix::fs::FileExt;
use std::path::Path;

/// Bytes per block (read and CRC'd by one task).
const BLOCK: usize = 4 << 20;

/// The CRC32 of each `BLOCK` of a byte string.
pub struct BlockCrcs(Vec<crc32fast::Hasher>);

impl BlockCrcs {
    /// The block CRCs of bytes already in memory (computed in parallel).
    pub fn of(data: &[u8]) -> Self {
        BlockCrcs(
            data.par_chunks(BLOCK)
                .map(|b| {
                    let mut h = crc32fast::Hasher::new();
                    h.update(b);
                    h
                })
                .collect(),
        )
    }

    /// The CRC32 of `data[..end]`, `data` being the bytes these CRCs were taken of.
    pub fn prefix(&self, data: &[u8], end: usize) -> u32 {
        let full = (end / BLOCK).min(self.0.len());
        let mut h = crc32fast::Hasher::new();
        for b in &self.0[..full] {
            h.combine(b);
        }
        h.update(&data[full * BLOCK..end]);
        h.finalize()
    }
}

/// The whole file and its block CRCs.
pub fn read(path: &Path) -> std::io::Result<(Vec<u8>, BlockCrcs)> {
    let file = File::open(path)?;
    let len = usize::try_from(file.metadata()?.len())
        .map_err(|_| std::io::Error::other("the file is too large for memory"))?;
    // Zeroed pages come lazily from the kernel; each task faults in and fills its own.
    let mut data = vec![0u8; len];
    let crcs = data
        .par_chunks_mut(BLOCK)
        .enumerate()
        .map(|(i, b)| {
            file.read_exact_at(b, (i * BLOCK) as u64)?;
            let mut h = crc32fast::Hasher::new();
            h.update(b);
            Ok(h)
        })
        .collect::<std::io::Result<Vec<_>>>()?;
    Ok((data, BlockCrcs(crcs)))
}

/// The CRC32 of the file's first `end` bytes, read in blocks on all cores.
pub fn file_crc(file: &File, end: usize) -> std::io::Result<u32> {
    // Pieces that stay in a core's L2 between the copy out of the page cache and the CRC.
    const PIECE: usize = 256 << 10;
    let blocks: Vec<crc32fast::Hasher> = (0..end.div_ceil(PIECE))
        .into_par_iter()
        .map_init(
            || vec![0u8; PIECE],
            |buf, i| {
                let n = PIECE.min(end - i * PIECE);
                file.read_exact_at(&mut buf[..n], (i * PIECE) as u64)?;
                let mut h = crc32fast::Hasher::new();
                h.update(&buf[..n]);
                Ok(h)
            },
        )
        .collect::<std::io::Result<_>>()?;
    let mut h = crc32fast::Hasher::new();
    for b in &blocks {
        h.combine(b);
    }
    Ok(h.finalize())
}

/// Bytes of the footer record and the closing magic.
const FOOTER: usize = 1 + 8 + 20 + 8;

/// A finished, indexed file read without its frame chunks' bodies: a buffer the size of the
/// file in which those bodies are untouched zero pages (never faulted in), and the file.
/// `None` when the file does not look like one (no footer, no index, anything odd): the
/// caller then reads it whole, and its checks say what is wrong.
pub fn read_sparse(path: &Path) -> std::io::Result<Option<(Vec<u8>, File)>> {
    let file = File::open(path)?;
    let Ok(len) = usize::try_from(file.metadata()?.len()) else {
        return Ok(None);
    };
    if len < 8 + FOOTER + 13 {
        return Ok(None);
    }
    let mut data = vec![0u8; len];
    let tail = len - FOOTER;
    file.read_exact_at(&mut data[tail..], tail as u64)?;
    let foot = &data[tail..];
    if foot[0] != super::scan::OP_FOOTER || &foot[FOOTER - 8..] != super::scan::MAGIC {
        return Ok(None);
    }
    let summary = u64::from_le_bytes(foot[9..17].try_into().expect("8 bytes")) as usize;
    if summary < 8 + 13 || summary > tail {
        return Ok(None);
    }
    // Data End and the summary section.
    file.read_exact_at(&mut data[summary - 13..tail], (summary - 13) as u64)?;
    let Some((at, n)) = index_record(&data[summary..tail]) else {
        return Ok(None);
    };
    if at.checked_add(n).is_none_or(|e| e > summary - 13) {
        return Ok(None);
    }
    file.read_exact_at(&mut data[at..at + n], at as u64)?;
    let Some(listed) = (|| {
        let mut c = super::scan::Cur::new(&data[at..at + n]);
        let op = c.take(1, "").ok()?[0];
        let len = c.u64("").ok()?;
        let body = c.take(len, "").ok()?;
        let (name, map) = super::scan::metadata(body).ok()?;
        (op == super::scan::OP_METADATA && name == super::index::INDEX_NAME)
            .then(|| super::index::decode(&map).ok())?
    })() else {
        return Ok(None);
    };
    // The frame chunks' bodies, in file order, each after its 9-byte record header.
    let mut skip: Vec<(usize, usize)> = Vec::with_capacity(listed.len());
    for c in &listed {
        let Some(o) = usize::try_from(c.offset).ok().filter(|o| o + 9 <= at) else {
            return Ok(None);
        };
        file.read_exact_at(&mut data[o..o + 9], o as u64)?;
        let body = u64::from_le_bytes(data[o + 1..o + 9].try_into().expect("8 bytes"));
        let end = usize::try_from(body)
            .ok()
            .and_then(|b| (o + 9).checked_add(b));
        match end {
            Some(end) if end <= at && skip.last().is_none_or(|s| s.1 <= o) => {
                skip.push((o + 9, end))
            }
            _ => return Ok(None),
        }
    }
    // Everything else of the data section, read in parallel.
    let mut wanted = Vec::with_capacity(skip.len() + 1);
    let mut from = 0;
    for &(a, b) in skip.iter().chain([&(summary - 13, summary - 13)]) {
        let mut start = from;
        while start < a {
            let end = a.min(start + BLOCK);
            wanted.push((start, end));
            start = end;
        }
        from = b;
    }
    let mut pieces = Vec::with_capacity(wanted.len());
    let mut rest: &mut [u8] = &mut data;
    let mut base = 0;
    for &(a, b) in &wanted {
        let (_, r) = std::mem::take(&mut rest).split_at_mut(a - base);
        let (piece, r) = r.split_at_mut(b - a);
        pieces.push((a, piece));
        (rest, base) = (r, b);
    }
    pieces
        .into_par_iter()
        .try_for_each(|(a, piece)| file.read_exact_at(piece, a as u64))?;
    Ok(Some((data, file)))
}

/// Offset and length of the `grainline.index` metadata record, from the summary's metadata
/// index records.
fn index_record(summary: &[u8]) -> Option<(usize, usize)> {
    let mut c = super::scan::Cur::new(summary);
    while !c.rest().is_empty() {
        let op = c.take(1, "").ok()?[0];
        let len = c.u64("").ok()?;
        let body = c.take(len, "").ok()?;
        if op == OP_METADATA_INDEX {
            let mut b = super::scan::Cur::new(body);
            let (at, n) = (b.u64("").ok()?, b.u64("").ok()?);
            if b.string("").ok()? == super::index::INDEX_NAME {
                return Some((usize::try_from(at).ok()?, usize::try_from(n).ok()?));
            }
        }
    }
    None
}

const OP_METADATA_INDEX: u8 = 0x0D;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prefix_crcs_equal_a_straight_crc() {
        let data: Vec<u8> = (0..3 * BLOCK + 12345)
            .map(|i| ((i as u64 * 2654435761) >> 13) as u8)
            .collect();
        let crcs = BlockCrcs::of(&data);
        for end in [0, 1, BLOCK - 1, BLOCK, BLOCK + 1, 3 * BLOCK, data.len()] {
            assert_eq!(
                crcs.prefix(&data, end),
                crc32fast::hash(&data[..end]),
                "{end}"
            );
        }
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("blob");
        std::fs::write(&path, &data).unwrap();
        let (back, crcs) = read(&path).unwrap();
        assert_eq!(back, data);
        assert_eq!(crcs.prefix(&back, data.len()), crc32fast::hash(&data));
    }
}
