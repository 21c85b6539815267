//! Serde helpers that store f64 as their IEEE bit patterns (u64), so a saved state restores
//! bit-exactly through any format (JSON float parsing need not round-trip every value).

use serde::{Deserialize, Deserializer, Serialize, Serializer};

pub mod one {
    use super::*;
    pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        x.to_bits().serialize(s)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        u64::deserialize(d).map(f64::from_bits)
    }
}

pub mod vec {
    use super::*;
    pub fn serialize<S: Serializer>(x: &[f64], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(x.iter().map(|v| v.to_bits()))
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        Vec::<u64>::deserialize(d).map(|v| v.into_iter().map(f64::from_bits).collect())
    }
}

pub mod pair {
    use super::*;
    pub fn serialize<S: Serializer>(x: &[f64; 2], s: S) -> Result<S::Ok, S::Error> {
        [x[0].to_bits(), x[1].to_bits()].serialize(s)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
        <[u64; 2]>::deserialize(d).map(|b| [f64::from_bits(b[0]), f64::from_bits(b[1])])
    }
}

pub mod vecvec {
    use super::*;
    pub fn serialize<S: Serializer>(x: &[Vec<f64>], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(
            x.iter()
                .map(|a| a.iter().map(|v| v.to_bits()).collect::<Vec<u64>>()),
        )
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Vec<f64>>, D::Error> {
        Vec::<Vec<u64>>::deserialize(d).map(|v| {
            v.into_iter()
                .map(|a| a.into_iter().map(f64::from_bits).collect())
                .collect()
        })
    }
}

/// 64-bit digest over words: FNV-1a's xor-multiply applied per 64-bit word, then a final
/// avalanche (xor-shift-multiply) so nearby states give unrelated digests.
#[derive(Clone, Copy, Debug)]
pub struct Digest(u64);

impl Default for Digest {
    fn default() -> Self {
        Digest(0xcbf2_9ce4_8422_2325)
    }
}

impl Digest {
    #[inline]
    pub fn word(&mut self, w: u64) {
        self.0 = (self.0 ^ w).wrapping_mul(0x0000_0100_0000_01b3);
        self.0 ^= self.0 >> 29;
    }
    pub fn f64(&mut self, x: f64) {
        self.word(x.to_bits());
    }
    pub fn finish(self) -> u64 {
        let mut h = self.0;
        h ^= h >> 33;
        h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
        h ^= h >> 33;
        h = h.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
        h ^ (h >> 33)
    }
}
