//! The protobuf wire format by hand, for the few flat messages a recording holds: no
//! `protoc`, no generated code, and decoding that treats every length as untrusted.

use super::RecordError;

pub const VARINT: u8 = 0;
pub const FIXED64: u8 = 1;
pub const LEN: u8 = 2;

/// Appends fields to a message buffer. Every field is written, zeros included (valid proto3),
/// so messages of one type have one layout.
pub struct Enc<'a> {
    buf: &'a mut Vec<u8>,
}

impl<'a> Enc<'a> {
    pub fn new(buf: &'a mut Vec<u8>) -> Self {
        Enc { buf }
    }
    fn out(&mut self) -> &mut Vec<u8> {
        self.buf
    }
    pub fn varint_raw(&mut self, mut v: u64) {
        let out = self.out();
        while v >= 0x80 {
            out.push((v as u8) | 0x80);
            v >>= 7;
        }
        out.push(v as u8);
    }
    fn tag(&mut self, field: u32, wire: u8) {
        self.varint_raw(((field as u64) << 3) | wire as u64);
    }
    pub fn uint(&mut self, field: u32, v: u64) {
        self.tag(field, VARINT);
        self.varint_raw(v);
    }
    pub fn double(&mut self, field: u32, v: f64) {
        self.fixed64(field, v.to_bits());
    }
    pub fn fixed64(&mut self, field: u32, v: u64) {
        self.tag(field, FIXED64);
        self.out().extend_from_slice(&v.to_le_bytes());
    }
    pub fn bytes(&mut self, field: u32, v: &[u8]) {
        self.tag(field, LEN);
        self.varint_raw(v.len() as u64);
        self.out().extend_from_slice(v);
    }
    pub fn string(&mut self, field: u32, v: &str) {
        self.bytes(field, v.as_bytes());
    }
    /// A nested message, encoded by `f` into a scratch buffer.
    pub fn message(&mut self, field: u32, f: impl FnOnce(&mut Enc)) {
        let mut inner = Vec::new();
        f(&mut Enc::new(&mut inner));
        self.bytes(field, &inner);
    }
}

/// Writes a flat message into an array of its largest encoding (the per-frame path: no
/// allocation, no growth checks). Fields written first sit at constant offsets, so once
/// inlined their stores need no bounds checks: write the fixed-size fields first, then the
/// varints. Overrunning the array is a bug and panics.
pub struct Put<'a, const N: usize> {
    buf: &'a mut [u8; N],
    pos: usize,
}

impl<'a, const N: usize> Put<'a, N> {
    #[inline(always)]
    pub fn new(buf: &'a mut [u8; N]) -> Self {
        Put { buf, pos: 0 }
    }
    /// Bytes written so far.
    #[inline(always)]
    pub fn len(&self) -> usize {
        self.pos
    }
    pub fn is_empty(&self) -> bool {
        self.pos == 0
    }
    #[inline(always)]
    fn varint_raw(&mut self, mut v: u64) {
        if v < 0x80 {
            self.buf[self.pos] = v as u8;
            self.pos += 1;
            return;
        }
        while v >= 0x80 {
            self.buf[self.pos] = (v as u8) | 0x80;
            self.pos += 1;
            v >>= 7;
        }
        self.buf[self.pos] = v as u8;
        self.pos += 1;
    }
    /// A field number below 16 (a one-byte tag).
    #[inline(always)]
    pub fn uint(&mut self, field: u32, v: u64) {
        debug_assert!(field < 16);
        self.buf[self.pos] = ((field << 3) as u8) | VARINT;
        self.pos += 1;
        self.varint_raw(v);
    }
    /// A field number below 16 (a one-byte tag).
    #[inline(always)]
    pub fn fixed64(&mut self, field: u32, v: u64) {
        debug_assert!(field < 16);
        let p = self.pos;
        self.buf[p] = ((field << 3) as u8) | FIXED64;
        self.buf[p + 1..p + 9].copy_from_slice(&v.to_le_bytes());
        self.pos = p + 9;
    }
    #[inline(always)]
    pub fn double(&mut self, field: u32, v: f64) {
        self.fixed64(field, v.to_bits());
    }
}

/// The most bytes a field takes: its tag (field < 16: one byte) and a 10-byte varint or 8 bytes.
pub const MAX_VARINT_FIELD: usize = 11;
pub const FIXED64_FIELD: usize = 9;

/// One decoded field value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value<'a> {
    Varint(u64),
    Fixed64(u64),
    Fixed32(u32),
    Bytes(&'a [u8]),
}

impl<'a> Value<'a> {
    pub fn as_u64(self, what: &str) -> Result<u64, RecordError> {
        match self {
            Value::Varint(v) | Value::Fixed64(v) => Ok(v),
            _ => Err(RecordError::decode(format!(
                "field {what} has the wrong wire type"
            ))),
        }
    }
    pub fn as_f64(self, what: &str) -> Result<f64, RecordError> {
        match self {
            Value::Fixed64(v) => Ok(f64::from_bits(v)),
            _ => Err(RecordError::decode(format!("field {what} is not a double"))),
        }
    }
    pub fn as_bytes(self, what: &str) -> Result<&'a [u8], RecordError> {
        match self {
            Value::Bytes(b) => Ok(b),
            _ => Err(RecordError::decode(format!(
                "field {what} is not length-delimited"
            ))),
        }
    }
    pub fn as_str(self, what: &str) -> Result<&'a str, RecordError> {
        std::str::from_utf8(self.as_bytes(what)?)
            .map_err(|_| RecordError::decode(format!("field {what} is not valid utf-8")))
    }
}

/// Iterates the (field number, value) pairs of one message; unknown fields are the
/// caller's to skip, so newer writers stay readable.
pub struct Dec<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> Dec<'a> {
    pub fn new(buf: &'a [u8]) -> Self {
        Dec { buf, pos: 0 }
    }
    fn varint(&mut self) -> Result<u64, RecordError> {
        let mut v: u64 = 0;
        for shift in (0..64).step_by(7) {
            let Some(&b) = self.buf.get(self.pos) else {
                return Err(RecordError::decode("message ends inside a varint"));
            };
            self.pos += 1;
            v |= ((b & 0x7f) as u64) << shift;
            if b & 0x80 == 0 {
                return Ok(v);
            }
        }
        Err(RecordError::decode("varint longer than 10 bytes"))
    }
    fn take(&mut self, n: u64) -> Result<&'a [u8], RecordError> {
        let rest = self.buf.len() - self.pos;
        if n > rest as u64 {
            return Err(RecordError::decode(format!(
                "field of {n} bytes overruns its message ({rest} left)"
            )));
        }
        let s = &self.buf[self.pos..self.pos + n as usize];
        self.pos += n as usize;
        Ok(s)
    }
    /// The next field, or `None` at the end of the message.
    pub fn field(&mut self) -> Result<Option<(u32, Value<'a>)>, RecordError> {
        if self.pos >= self.buf.len() {
            return Ok(None);
        }
        let key = self.varint()?;
        let field = u32::try_from(key >> 3)
            .map_err(|_| RecordError::decode("field number out of range"))?;
        let v = match (key & 7) as u8 {
            VARINT => Value::Varint(self.varint()?),
            FIXED64 => Value::Fixed64(u64::from_le_bytes(
                self.take(8)?.try_into().expect("8 bytes"),
            )),
            LEN => {
                let n = self.varint()?;
                Value::Bytes(self.take(n)?)
            }
            5 => Value::Fixed32(u32::from_le_bytes(
                self.take(4)?.try_into().expect("4 bytes"),
            )),
            w => return Err(RecordError::decode(format!("unsupported wire type {w}"))),
        };
        Ok(Some((field, v)))
    }
}

/// Reads a message laid out exactly as our writers lay it out (each field once, in order,
/// one-byte tags): the fast path for frames. `None` at the first surprise, after which the
/// caller decodes with `Dec`, so what is accepted and the errors given stay `Dec`'s.
pub struct Expect<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> Expect<'a> {
    pub fn new(buf: &'a [u8]) -> Self {
        Expect { buf, pos: 0 }
    }
    #[inline(always)]
    fn tag(&mut self, field: u32, wire: u8) -> Option<()> {
        let want = ((field << 3) as u8) | wire;
        (field < 16 && *self.buf.get(self.pos)? == want).then(|| self.pos += 1)
    }
    #[inline(always)]
    pub fn uint(&mut self, field: u32) -> Option<u64> {
        self.tag(field, VARINT)?;
        let mut v: u64 = 0;
        for shift in (0..64).step_by(7) {
            let b = *self.buf.get(self.pos)?;
            self.pos += 1;
            v |= ((b & 0x7f) as u64) << shift;
            if b & 0x80 == 0 {
                return Some(v);
            }
        }
        None
    }
    #[inline(always)]
    pub fn fixed64(&mut self, field: u32) -> Option<u64> {
        self.tag(field, FIXED64)?;
        let b = self.buf.get(self.pos..self.pos + 8)?;
        self.pos += 8;
        Some(u64::from_le_bytes(b.try_into().ok()?))
    }
    #[inline(always)]
    pub fn double(&mut self, field: u32) -> Option<f64> {
        self.fixed64(field).map(f64::from_bits)
    }
    /// Whether the whole message was read.
    pub fn done(&self) -> bool {
        self.pos == self.buf.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn varints_round_trip_at_the_edges() {
        for v in [0, 1, 127, 128, 300, u32::MAX as u64, u64::MAX] {
            let mut b = Vec::new();
            Enc::new(&mut b).uint(7, v);
            let mut d = Dec::new(&b);
            assert_eq!(d.field().unwrap(), Some((7, Value::Varint(v))));
            assert_eq!(d.field().unwrap(), None);
        }
    }

    #[test]
    fn lengths_past_the_end_are_errors_not_panics() {
        let mut b = Vec::new();
        Enc::new(&mut b).bytes(1, b"hello");
        for cut in 0..b.len() {
            let mut d = Dec::new(&b[..cut]);
            let r = d.field();
            assert!(
                cut == 0 && matches!(r, Ok(None)) || r.is_err(),
                "cut {cut}: {r:?}"
            );
        }
        // A length of 2^63 must not be trusted.
        let evil = [0x0a, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x7f];
        assert!(Dec::new(&evil).field().is_err());
    }
}
