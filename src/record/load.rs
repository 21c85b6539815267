//! Loading a recording into memory: the file read in blocks on all cores, each block's CRC
//! taken while it is still in cache, so checking the data section's CRC afterwards is a
//! combination of block CRCs instead of a second, serial pass over a file of 100+ MB.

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
