//! The frame-chunk index a finished recording carries: a standard MCAP metadata record
//! (`grainline.index`, written just before Data End) listing every chunk that holds only
//! frames, with its frame count, first and last index and times. A reader that has it
//! skips inflating those chunks when opening (verify inflates each once, in its segments);
//! everything else (scene, keyframes, steers, end) sits in chunks of its own that are
//! still read. Plain text values, so any MCAP tool shows what it says.

use super::RecordError;
use std::collections::BTreeMap;

/// Name of the metadata record.
pub const INDEX_NAME: &str = "grainline.index";
/// Version of the index's layout (key `format`).
const FORMAT: &str = "1";

/// One chunk of frames: where it is and what it holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameChunk {
    /// Byte offset of the chunk record in the file.
    pub offset: u64,
    pub count: u64,
    pub first: u64,
    pub last: u64,
    pub t_first: f64,
    pub t_last: f64,
}

impl FrameChunk {
    /// A chunk whose first frame is `index` at time `t`.
    pub fn starting(index: u64, t: f64) -> Self {
        FrameChunk {
            offset: 0,
            count: 1,
            first: index,
            last: index,
            t_first: t,
            t_last: t,
        }
    }

    #[inline]
    pub fn push(&mut self, index: u64, t: f64) {
        self.count += 1;
        (self.last, self.t_last) = (index, t);
    }
}

/// The metadata map for `chunks` (in file order). Times print in Rust's shortest form
/// that parses back to the same bits.
pub fn encode(chunks: &[FrameChunk]) -> BTreeMap<String, String> {
    let mut lines = String::with_capacity(chunks.len() * 48);
    for c in chunks {
        use std::fmt::Write;
        let _ = writeln!(
            lines,
            "{} {} {} {} {} {}",
            c.offset, c.count, c.first, c.last, c.t_first, c.t_last
        );
    }
    let count: u64 = chunks.iter().map(|c| c.count).sum();
    [
        ("format".to_string(), FORMAT.to_string()),
        (
            "columns".to_string(),
            "offset count first last t_first t_last".to_string(),
        ),
        ("frames".to_string(), count.to_string()),
        ("frame_chunks".to_string(), lines),
    ]
    .into_iter()
    .collect()
}

/// The chunks an index lists, checked to be consistent with themselves (increasing
/// offsets and frame indices, counts that fit their ranges, the stated total).
pub fn decode(map: &[(String, String)]) -> Result<Vec<FrameChunk>, RecordError> {
    let bad = |what: String| RecordError::corrupt(format!("the {INDEX_NAME} metadata {what}"));
    let get = |k: &str| {
        map.iter()
            .find(|(key, _)| key == k)
            .map(|(_, v)| v.as_str())
            .ok_or_else(|| bad(format!("has no `{k}`")))
    };
    let format = get("format")?;
    if format != FORMAT {
        return Err(RecordError::Format(format!(
            "{INDEX_NAME} format `{format}` is not one this grainline reads ({FORMAT})"
        )));
    }
    let total: u64 = get("frames")?
        .parse()
        .map_err(|_| bad("has a `frames` total that is not a number".into()))?;
    let mut out: Vec<FrameChunk> = Vec::new();
    for (n, line) in get("frame_chunks")?.lines().enumerate() {
        let f: Vec<&str> = line.split(' ').collect();
        let line_err = || bad(format!("line {} `{line}` is not 6 numbers", n + 1));
        if f.len() != 6 {
            return Err(line_err());
        }
        let int = |s: &str| s.parse::<u64>().map_err(|_| line_err());
        let float = |s: &str| s.parse::<f64>().map_err(|_| line_err());
        let c = FrameChunk {
            offset: int(f[0])?,
            count: int(f[1])?,
            first: int(f[2])?,
            last: int(f[3])?,
            t_first: float(f[4])?,
            t_last: float(f[5])?,
        };
        let fits = c.count >= 1
            && c.first <= c.last
            && c.count - 1 <= c.last - c.first
            && (c.count > 1 || c.first == c.last);
        let follows = out
            .last()
            .is_none_or(|p| c.offset > p.offset && c.first > p.last);
        if !fits || !follows {
            return Err(bad(format!("line {} `{line}` is inconsistent", n + 1)));
        }
        out.push(c);
    }
    if out.iter().map(|c| c.count).sum::<u64>() != total {
        return Err(bad(format!(
            "lists chunks that do not add up to its {total} frames"
        )));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pairs(m: BTreeMap<String, String>) -> Vec<(String, String)> {
        m.into_iter().collect()
    }

    #[test]
    fn an_index_reads_back_bit_for_bit() {
        let mut a = FrameChunk::starting(1, 0.1);
        a.push(2, 0.2 + 1e-17);
        a.push(5, std::f64::consts::PI);
        a.offset = 100;
        let mut b = FrameChunk::starting(9, 1.0 / 3.0);
        b.offset = 9000;
        let back = decode(&pairs(encode(&[a, b]))).unwrap();
        assert_eq!(back, vec![a, b]);
        assert_eq!(back[0].t_last.to_bits(), std::f64::consts::PI.to_bits());
    }

    #[test]
    fn an_inconsistent_index_is_refused() {
        let mut a = FrameChunk::starting(10, 0.0);
        a.offset = 50;
        let mut b = a;
        b.offset = 60; // frames 10..=10 again: not after the previous chunk
        assert!(decode(&pairs(encode(&[a, b]))).is_err());
        let mut m = encode(&[a]);
        m.insert("frames".into(), "2".into());
        assert!(decode(&pairs(m)).is_err());
        let mut m = encode(&[a]);
        m.insert("frame_chunks".into(), "50 3 10 11 0 0\n".into());
        assert!(decode(&pairs(m)).is_err(), "3 frames cannot fit 10..=11");
        let mut m = encode(&[a]);
        m.insert("frame_chunks".into(), "50 1 x 10 0 0\n".into());
        assert!(decode(&pairs(m)).is_err());
        let mut m = encode(&[a]);
        m.remove("format");
        assert!(decode(&pairs(m)).is_err());
    }
}
