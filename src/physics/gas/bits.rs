//! Bit-exact serde for floats: restartable state stores every f64 as its IEEE bits (u64), so a
//! text format such as JSON (whose default float parsing may be off by an ulp) restarts exactly.
//! Use as `#[serde(with = "bits")]` on f64, Option<f64>, Vec<f64>, (f64, f64) and Ledger fields.

use super::ledger::Ledger;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

pub trait AsBits: Sized {
    type Repr: Serialize + DeserializeOwned;
    fn to_repr(&self) -> Self::Repr;
    fn from_repr(r: Self::Repr) -> Self;
    /// Serialises exactly as `to_repr().serialize(s)` would, without building the copy
    /// (keyframes of big states are written often).
    fn serialize_bits<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.to_repr().serialize(s)
    }
}

/// Serialises a value through its bits.
struct Bits<'a, T>(&'a T);

impl<T: AsBits> Serialize for Bits<'_, T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.0.serialize_bits(s)
    }
}

impl AsBits for f64 {
    type Repr = u64;
    fn to_repr(&self) -> u64 {
        self.to_bits()
    }
    fn from_repr(r: u64) -> f64 {
        f64::from_bits(r)
    }
}

impl<T: AsBits> AsBits for Vec<T> {
    type Repr = Vec<T::Repr>;
    fn to_repr(&self) -> Self::Repr {
        self.iter().map(T::to_repr).collect()
    }
    fn from_repr(r: Self::Repr) -> Self {
        r.into_iter().map(T::from_repr).collect()
    }
    fn serialize_bits<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.iter().map(Bits))
    }
}

impl<T: AsBits> AsBits for Option<T> {
    type Repr = Option<T::Repr>;
    fn to_repr(&self) -> Self::Repr {
        self.as_ref().map(T::to_repr)
    }
    fn from_repr(r: Self::Repr) -> Self {
        r.map(T::from_repr)
    }
}

impl<A: AsBits, B: AsBits> AsBits for (A, B) {
    type Repr = (A::Repr, B::Repr);
    fn to_repr(&self) -> Self::Repr {
        (self.0.to_repr(), self.1.to_repr())
    }
    fn from_repr(r: Self::Repr) -> Self {
        (A::from_repr(r.0), B::from_repr(r.1))
    }
}

impl AsBits for Ledger {
    type Repr = [u64; 7];
    fn to_repr(&self) -> [u64; 7] {
        [
            self.e_inj_left,
            self.e_abs_left,
            self.e_inj_right,
            self.e_abs_right,
            self.e_dis,
            self.e_kin,
            self.e_kin0,
        ]
        .map(f64::to_bits)
    }
    fn from_repr(r: [u64; 7]) -> Ledger {
        let f = r.map(f64::from_bits);
        Ledger {
            e_inj_left: f[0],
            e_abs_left: f[1],
            e_inj_right: f[2],
            e_abs_right: f[3],
            e_dis: f[4],
            e_kin: f[5],
            e_kin0: f[6],
        }
    }
}

pub fn serialize<T: AsBits, S: Serializer>(v: &T, s: S) -> Result<S::Ok, S::Error> {
    v.serialize_bits(s)
}

pub fn deserialize<'de, T: AsBits, D: Deserializer<'de>>(d: D) -> Result<T, D::Error> {
    T::Repr::deserialize(d).map(T::from_repr)
}

/// 64-bit digest of a stream of words (multiply–xorshift, xxhash-style avalanche).
#[derive(Clone, Copy, Debug)]
pub struct Digest(u64);

impl Default for Digest {
    fn default() -> Self {
        Digest(0xcbf2_9ce4_8422_2325)
    }
}

impl Digest {
    #[inline(always)]
    pub fn word(&mut self, w: u64) {
        let h = (self.0 ^ w).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        self.0 = h ^ (h >> 29);
    }
    #[inline(always)]
    pub fn f(&mut self, x: f64) {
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
