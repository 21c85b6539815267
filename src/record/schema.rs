//! The recording's message types: protobuf encode/decode for each channel and the
//! FileDescriptorSet that makes the channels self-describing (Foxglove, Rerun, Python `mcap`).

use super::RecordError;
use super::proto::{Dec, Enc, Expect, FIXED64_FIELD, MAX_VARINT_FIELD, Put};
use crate::run::{ChainFrame, Frame, GasEventKind, GasFrame, Steer};

/// Bumped when a message layout or the meaning of the recorded numbers changes. 2: a chain's
/// fixed-step time is n·dt, its run stops at round(t_end/dt) steps and its frame energy is
/// summed in lanes (schema 1 summed the steps, stopped at t ≥ t_end and summed the energy
/// grain by grain; `Recording::scene` replays those files that way). 3: a sonic-vacuum
/// chain's contacts exert no force at overlaps ≤ `chain::law::CONTACT_FLOOR` (schema ≤ 2:
/// ≤ `D_MIN`), so frames of runs that reach such overlaps have other bits; older files are
/// replayed unfloored.
pub const SCHEMA_VERSION: u32 = 3;
pub const PACKAGE: &str = "grainline";

/// The most bytes a `ChainStep` message takes.
pub const CHAIN_MAX: usize = 2 * MAX_VARINT_FIELD + 4 * FIXED64_FIELD;
/// The most bytes a `GasEvent` message takes.
pub const GAS_MAX: usize = 3 * MAX_VARINT_FIELD + 7 * FIXED64_FIELD;
/// The most bytes a frame message of either kind takes.
pub const FRAME_MAX: usize = if CHAIN_MAX > GAS_MAX {
    CHAIN_MAX
} else {
    GAS_MAX
};

/// A `ChainStep` into `out`; returns the length. Fixed-size fields first (see `Put`);
/// protobuf readers take fields in any order.
#[inline(always)]
pub fn put_chain(f: &ChainFrame, out: &mut [u8; CHAIN_MAX]) -> usize {
    let mut e = Put::new(out);
    e.double(2, f.t);
    e.double(3, f.energy);
    e.double(5, f.max_velocity);
    e.fixed64(6, f.digest);
    e.uint(1, f.step);
    e.uint(4, f.pulse_grain as u64);
    e.len()
}

/// A `GasEvent` into `out`; returns the length. Fixed-size fields first (see `Put`).
#[inline(always)]
pub fn put_gas(f: &GasFrame, out: &mut [u8; GAS_MAX]) -> usize {
    let mut e = Put::new(out);
    e.double(2, f.t);
    e.double(5, f.e_inj_left);
    e.double(6, f.e_abs_left);
    e.double(7, f.e_inj_right);
    e.double(8, f.e_abs_right);
    e.double(9, f.e_dis);
    e.fixed64(10, f.digest);
    e.uint(1, f.event);
    e.uint(3, f.kind as u64);
    e.uint(4, f.grain as u64);
    e.len()
}

fn append<const N: usize>(out: &mut Vec<u8>, put: impl FnOnce(&mut [u8; N]) -> usize) {
    let start = out.len();
    out.resize(start + N, 0);
    let room: &mut [u8; N] = (&mut out[start..]).try_into().expect("N bytes were added");
    let n = put(room);
    out.truncate(start + n);
}

pub fn encode_chain(f: &ChainFrame, out: &mut Vec<u8>) {
    append(out, |b| put_chain(f, b))
}

pub fn encode_gas(f: &GasFrame, out: &mut Vec<u8>) {
    append(out, |b| put_gas(f, b))
}

pub fn decode_chain(b: &[u8]) -> Result<ChainFrame, RecordError> {
    match expect_chain(b) {
        Some(f) => Ok(f),
        None => decode_chain_fields(b),
    }
}

/// The layout `put_chain` writes, read straight through.
#[inline]
fn expect_chain(b: &[u8]) -> Option<ChainFrame> {
    let mut e = Expect::new(b);
    let (t, energy, max_velocity, digest) =
        (e.double(2)?, e.double(3)?, e.double(5)?, e.fixed64(6)?);
    let f = ChainFrame {
        step: e.uint(1)?,
        t,
        energy,
        pulse_grain: u32::try_from(e.uint(4)?).ok()?,
        max_velocity,
        digest,
    };
    e.done().then_some(f)
}

fn decode_chain_fields(b: &[u8]) -> Result<ChainFrame, RecordError> {
    let mut f = ChainFrame {
        step: 0,
        t: 0.0,
        energy: 0.0,
        pulse_grain: 0,
        max_velocity: 0.0,
        digest: 0,
    };
    let mut d = Dec::new(b);
    while let Some((n, v)) = d.field()? {
        match n {
            1 => f.step = v.as_u64("step")?,
            2 => f.t = v.as_f64("t")?,
            3 => f.energy = v.as_f64("energy")?,
            4 => f.pulse_grain = small(v.as_u64("pulse_grain")?, "pulse_grain")?,
            5 => f.max_velocity = v.as_f64("max_velocity")?,
            6 => f.digest = v.as_u64("digest")?,
            _ => {}
        }
    }
    Ok(f)
}

pub fn decode_gas(b: &[u8]) -> Result<GasFrame, RecordError> {
    match expect_gas(b) {
        Some(f) => Ok(f),
        None => decode_gas_fields(b),
    }
}

/// The layout `put_gas` writes, read straight through.
#[inline]
fn expect_gas(b: &[u8]) -> Option<GasFrame> {
    let mut e = Expect::new(b);
    let t = e.double(2)?;
    let (e_inj_left, e_abs_left) = (e.double(5)?, e.double(6)?);
    let (e_inj_right, e_abs_right) = (e.double(7)?, e.double(8)?);
    let (e_dis, digest) = (e.double(9)?, e.fixed64(10)?);
    let f = GasFrame {
        event: e.uint(1)?,
        t,
        kind: kind_from(e.uint(3)?).ok()?,
        grain: u32::try_from(e.uint(4)?).ok()?,
        e_inj_left,
        e_abs_left,
        e_inj_right,
        e_abs_right,
        e_dis,
        digest,
    };
    e.done().then_some(f)
}

fn decode_gas_fields(b: &[u8]) -> Result<GasFrame, RecordError> {
    let mut f = GasFrame {
        event: 0,
        t: 0.0,
        kind: GasEventKind::Collision,
        grain: 0,
        e_inj_left: 0.0,
        e_abs_left: 0.0,
        e_inj_right: 0.0,
        e_abs_right: 0.0,
        e_dis: 0.0,
        digest: 0,
    };
    let mut d = Dec::new(b);
    while let Some((n, v)) = d.field()? {
        match n {
            1 => f.event = v.as_u64("event")?,
            2 => f.t = v.as_f64("t")?,
            3 => f.kind = kind_from(v.as_u64("kind")?)?,
            4 => f.grain = small(v.as_u64("grain")?, "grain")?,
            5 => f.e_inj_left = v.as_f64("e_inj_left")?,
            6 => f.e_abs_left = v.as_f64("e_abs_left")?,
            7 => f.e_inj_right = v.as_f64("e_inj_right")?,
            8 => f.e_abs_right = v.as_f64("e_abs_right")?,
            9 => f.e_dis = v.as_f64("e_dis")?,
            10 => f.digest = v.as_u64("digest")?,
            _ => {}
        }
    }
    Ok(f)
}

pub fn decode_frame(kind: &str, b: &[u8]) -> Result<Frame, RecordError> {
    Ok(if kind == "gas" {
        Frame::Gas(decode_gas(b)?)
    } else {
        Frame::Chain(decode_chain(b)?)
    })
}

fn small(v: u64, what: &str) -> Result<u32, RecordError> {
    u32::try_from(v).map_err(|_| RecordError::decode(format!("{what} = {v} does not fit 32 bits")))
}

fn kind_from(v: u64) -> Result<GasEventKind, RecordError> {
    Ok(match v {
        0 => GasEventKind::Collision,
        1 => GasEventKind::WallLeft,
        2 => GasEventKind::WallRight,
        3 => GasEventKind::Step,
        _ => return Err(RecordError::decode(format!("unknown gas event kind {v}"))),
    })
}

/// A full-state keyframe after frame `index`.
pub fn encode_keyframe(index: u64, t: f64, state: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(state.len() + 32);
    let mut e = Enc::new(&mut out);
    e.uint(1, index);
    e.double(2, t);
    e.bytes(3, state);
    out
}

pub fn decode_keyframe(b: &[u8]) -> Result<(u64, f64, Vec<u8>), RecordError> {
    let (mut index, mut t, mut state) = (0, 0.0, Vec::new());
    let mut d = Dec::new(b);
    while let Some((n, v)) = d.field()? {
        match n {
            1 => index = v.as_u64("index")?,
            2 => t = v.as_f64("t")?,
            3 => state = v.as_bytes("state")?.to_vec(),
            _ => {}
        }
    }
    Ok((index, t, state))
}

/// Steers carry both plot-friendly fields and their serde JSON, which is what is decoded.
pub fn encode_steer(index: u64, t: f64, s: &Steer) -> Vec<u8> {
    let mut out = Vec::new();
    let mut e = Enc::new(&mut out);
    e.uint(1, index);
    e.double(2, t);
    match s {
        Steer::WallTemperatures { t_left, t_right } => {
            e.string(3, "walls");
            e.double(4, *t_left);
            e.double(5, *t_right);
        }
        Steer::Gamma(g) => {
            e.string(3, "gamma");
            e.double(6, *g);
        }
    }
    e.string(7, &serde_json::to_string(s).expect("steers serialise"));
    out
}

pub fn decode_steer(b: &[u8]) -> Result<(u64, f64, Steer), RecordError> {
    let (mut index, mut t, mut json) = (0, 0.0, "");
    let mut d = Dec::new(b);
    while let Some((n, v)) = d.field()? {
        match n {
            1 => index = v.as_u64("index")?,
            2 => t = v.as_f64("t")?,
            7 => json = v.as_str("json")?,
            _ => {}
        }
    }
    let s =
        serde_json::from_str(json).map_err(|e| RecordError::decode(format!("steer json: {e}")))?;
    Ok((index, t, s))
}

#[derive(Clone, Copy)]
pub enum Ty {
    Double = 1,
    Uint64 = 4,
    Fixed64 = 6,
    String = 9,
    Bytes = 12,
    Uint32 = 13,
    Enum = 14,
}

/// (message name, fields as (name, number, type)).
pub type MessageDef = (&'static str, &'static [(&'static str, u32, Ty)]);

pub const CHAIN_STEP: MessageDef = (
    "ChainStep",
    &[
        ("step", 1, Ty::Uint64),
        ("t", 2, Ty::Double),
        ("energy", 3, Ty::Double),
        ("pulse_grain", 4, Ty::Uint32),
        ("max_velocity", 5, Ty::Double),
        ("digest", 6, Ty::Fixed64),
    ],
);
pub const GAS_EVENT: MessageDef = (
    "GasEvent",
    &[
        ("event", 1, Ty::Uint64),
        ("t", 2, Ty::Double),
        ("kind", 3, Ty::Enum),
        ("grain", 4, Ty::Uint32),
        ("e_inj_left", 5, Ty::Double),
        ("e_abs_left", 6, Ty::Double),
        ("e_inj_right", 7, Ty::Double),
        ("e_abs_right", 8, Ty::Double),
        ("e_dis", 9, Ty::Double),
        ("digest", 10, Ty::Fixed64),
    ],
);
pub const KEYFRAME: MessageDef = (
    "Keyframe",
    &[
        ("index", 1, Ty::Uint64),
        ("t", 2, Ty::Double),
        ("state", 3, Ty::Bytes),
    ],
);
pub const STEER: MessageDef = (
    "Steer",
    &[
        ("index", 1, Ty::Uint64),
        ("t", 2, Ty::Double),
        ("parameter", 3, Ty::String),
        ("t_left", 4, Ty::Double),
        ("t_right", 5, Ty::Double),
        ("gamma", 6, Ty::Double),
        ("json", 7, Ty::String),
    ],
);
pub const SCENE: MessageDef = (
    "Scene",
    &[
        ("scene_toml", 1, Ty::String),
        ("scene_name", 2, Ty::String),
        ("kind", 3, Ty::String),
        ("seed", 4, Ty::Uint64),
        ("version", 5, Ty::String),
        ("schema_version", 6, Ty::Uint32),
        ("every", 7, Ty::Uint64),
        ("keyframe_every", 8, Ty::Uint64),
    ],
);
pub const RUN_END: MessageDef = (
    "RunEnd",
    &[
        ("reason", 1, Ty::String),
        ("detail", 2, Ty::String),
        ("index", 3, Ty::Uint64),
        ("t", 4, Ty::Double),
        ("wall_s", 5, Ty::Double),
        ("summary_json", 6, Ty::String),
    ],
);
pub const MESSAGES: [MessageDef; 6] = [CHAIN_STEP, GAS_EVENT, KEYFRAME, STEER, SCENE, RUN_END];
pub const GAS_EVENT_KINDS: [(&str, i32); 4] = [
    ("COLLISION", 0),
    ("WALL_LEFT", 1),
    ("WALL_RIGHT", 2),
    ("STEP", 3),
];

/// `grainline.<name>`: the schema name the MCAP protobuf profile expects.
pub fn full_name(def: &MessageDef) -> String {
    format!("{PACKAGE}.{}", def.0)
}

/// The serialized `google.protobuf.FileDescriptorSet` for `grainline.proto` (all messages).
pub fn descriptor_set() -> Vec<u8> {
    let mut out = Vec::new();
    Enc::new(&mut out).message(1, |file| {
        file.string(1, "grainline.proto");
        file.string(2, PACKAGE);
        for (name, fields) in MESSAGES {
            file.message(4, |m| {
                m.string(1, name);
                for &(fname, number, ty) in fields {
                    m.message(2, |f| {
                        f.string(1, fname);
                        f.uint(3, number as u64);
                        f.uint(4, 1); // LABEL_OPTIONAL
                        f.uint(5, ty as u64);
                        if matches!(ty, Ty::Enum) {
                            f.string(6, ".grainline.GasEventKind");
                        }
                        f.string(10, fname);
                    });
                }
            });
        }
        file.message(5, |en| {
            en.string(1, "GasEventKind");
            for (vname, number) in GAS_EVENT_KINDS {
                en.message(2, |v| {
                    v.string(1, vname);
                    v.uint(2, number as u64);
                });
            }
        });
        file.string(12, "proto3");
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_at_their_largest_fit_and_decode_back() {
        let c = ChainFrame {
            step: u64::MAX,
            t: -0.0,
            energy: f64::MAX,
            pulse_grain: u32::MAX,
            max_velocity: f64::MIN_POSITIVE,
            digest: u64::MAX,
        };
        let mut b = Vec::new();
        encode_chain(&c, &mut b);
        assert!(b.len() <= CHAIN_MAX);
        assert_eq!(decode_chain(&b).unwrap(), c);
        let g = GasFrame {
            event: u64::MAX,
            t: 1e300,
            kind: GasEventKind::Step,
            grain: u32::MAX,
            e_inj_left: 1.0,
            e_abs_left: 2.0,
            e_inj_right: 3.0,
            e_abs_right: 4.0,
            e_dis: 5.0,
            digest: 7,
        };
        let mut b = vec![0xAA];
        encode_gas(&g, &mut b);
        assert!(b.len() <= 1 + GAS_MAX);
        assert_eq!(decode_gas(&b[1..]).unwrap(), g);
    }

    #[test]
    fn the_fast_path_and_the_field_decoder_agree() {
        let g = GasFrame {
            event: 300,
            t: 0.25,
            kind: GasEventKind::WallLeft,
            grain: 0,
            e_inj_left: 1.5,
            e_abs_left: 2.5,
            e_inj_right: 0.0,
            e_abs_right: 0.0,
            e_dis: 1e-9,
            digest: u64::MAX - 3,
        };
        let mut b = Vec::new();
        encode_gas(&g, &mut b);
        assert_eq!(expect_gas(&b), Some(g));
        assert_eq!(decode_gas_fields(&b).unwrap(), g);
        // Another writer's order (digest first, zeros left out) takes the field decoder.
        let mut other = Vec::new();
        let mut e = Enc::new(&mut other);
        e.fixed64(10, g.digest);
        e.uint(1, g.event);
        e.double(2, g.t);
        e.uint(3, g.kind as u64);
        e.double(5, g.e_inj_left);
        e.double(6, g.e_abs_left);
        e.double(9, g.e_dis);
        assert_eq!(expect_gas(&other), None);
        assert_eq!(decode_gas(&other).unwrap(), g);
        // A cut or padded message is never taken by the fast path.
        for cut in 0..b.len() {
            assert_eq!(expect_gas(&b[..cut]), None, "cut {cut}");
        }
        b.push(0);
        assert_eq!(expect_gas(&b), None);
    }
}
