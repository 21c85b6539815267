//! Every scene key: its type, accepted range, default and meaning. The single source for
//! validation, `--set`, the TUI form and the README's scene reference.

/// Which kind of scene a key belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scope {
    Both,
    Chain,
    Gas,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Ty {
    /// A real number in a range; `*_open` excludes the bound.
    Float {
        min: f64,
        min_open: bool,
        max: f64,
        max_open: bool,
    },
    Int {
        min: i64,
        max: i64,
    },
    Choice(&'static [&'static str]),
    Bool,
    /// A list of reals, each ≥ min.
    FloatList {
        min: f64,
        max_len: usize,
    },
    Text,
    /// A table whose presence switches an effect on.
    Effect,
}

#[derive(Clone, Copy, Debug)]
pub struct KeyDef {
    pub key: &'static str,
    pub scope: Scope,
    pub ty: Ty,
    pub default: &'static str,
    pub help: &'static str,
}

const INF: f64 = f64::INFINITY;
/// Largest precompression δ a scene accepts. The model has no length scale of its own beyond
/// the impact's (δ is in units of the sonic-vacuum impact compression), so the bound only keeps
/// F(δ) and the contact stiffness F'(δ) (which sets the step, warned about) of sane size:
/// at δ = 100 and B̃ = 20, F'(δ) ≈ 1.2e12.
pub const MAX_DELTA: f64 = 100.0;
const fn pos() -> Ty {
    Ty::Float {
        min: 0.0,
        min_open: true,
        max: INF,
        max_open: true,
    }
}
const fn nonneg() -> Ty {
    Ty::Float {
        min: 0.0,
        min_open: false,
        max: INF,
        max_open: true,
    }
}
/// A count with the bound the engines can hold; memory (`budget.rs`) may bound it further.
const fn count(min: i64, max: i64) -> Ty {
    Ty::Int { min, max }
}

/// Largest grain count: the gas heap indexes grains with `u32`, and 10^9 grains is already
/// ~200-300 GB of state, beyond any machine this runs on (the memory check says so first).
pub const MAX_GRAINS: i64 = 1_000_000_000;
/// Largest profile bin count: each bin costs ~8 KB over a run (256 blocks of sums, kept in
/// the keyframes too), so 10^6 bins is ~8 GB.
pub const MAX_BINS: i64 = 1_000_000;
/// Largest stride or event count: 10^15 events is years of computing at 10^7 events/s.
pub const MAX_EVENTS: i64 = 1_000_000_000_000_000;
/// Largest chain damping γ: far past the overdamped regime (γ ~ 1 already stops the pulse
/// within a few grains); the bound keeps γ·ḋ finite and the step-resolution warning honest.
pub const CHAIN_GAMMA_MAX: f64 = 1e3;
/// Most momentum snapshots of a chain run (each holds N momenta).
pub const MAX_SNAPSHOTS: usize = 10_000;
const fn key(
    key: &'static str,
    scope: Scope,
    ty: Ty,
    default: &'static str,
    help: &'static str,
) -> KeyDef {
    KeyDef {
        key,
        scope,
        ty,
        default,
        help,
    }
}

mod words;
pub use words::suggest;

use Scope::{Both, Chain, Gas};

pub const CHAIN_METHODS: &[&str] = &["gear6", "verlet", "rk4", "dop853"];
pub const GAS_METHODS: &[&str] = &["event", "soft"];

/// All keys, in the order the reference and the form show them.
pub const KEYS: &[KeyDef] = &[
    key(
        "kind",
        Both,
        Ty::Choice(&["chain", "gas"]),
        "(required)",
        "which system: an O-ring chain or a granular gas",
    ),
    key(
        "name",
        Both,
        Ty::Text,
        "file stem",
        "short name used for recordings",
    ),
    key(
        "description",
        Both,
        Ty::Text,
        "\"\"",
        "one line shown in the scene picker",
    ),
    key(
        "chain.grains",
        Chain,
        count(2, MAX_GRAINS),
        "(required)",
        "number of grains N; grain 1 is struck with unit speed",
    ),
    key(
        "chain.b",
        Chain,
        nonneg(),
        "0",
        "B̃, weight of the d^6 term of F(d) = d^{3/2} + B̃ d^6 (0 = pure 3/2 law)",
    ),
    key(
        "effects.precompression",
        Chain,
        Ty::Effect,
        "off",
        "constant precompression held by end forces",
    ),
    key(
        "effects.precompression.delta",
        Chain,
        Ty::Float {
            min: 0.0,
            min_open: true,
            max: MAX_DELTA,
            max_open: false,
        },
        "(required)",
        "static overlap δ of every contact",
    ),
    key(
        "effects.gravity",
        Chain,
        Ty::Effect,
        "off",
        "vertical column: each grain's weight, bottom grain on a rigid wall",
    ),
    key(
        "effects.gravity.g",
        Chain,
        Ty::Float {
            min: 0.0,
            min_open: true,
            max: INF,
            max_open: true,
        },
        "(required)",
        "weight of one grain g; contact below grain k carries k·g",
    ),
    key(
        "effects.wall",
        Chain,
        Ty::Effect,
        "off (on with gravity)",
        "rigid wall below the last grain, same contact law",
    ),
    key(
        "integrator.method",
        Both,
        Ty::Choice(&["gear6", "verlet", "rk4", "dop853", "event", "soft"]),
        "gear6 | event",
        "chain: gear6, verlet, rk4, dop853; gas: event (instantaneous collisions) or soft (finite contacts)",
    ),
    key(
        "integrator.dt",
        Both,
        pos(),
        "1e-3 (chain), 1e-2 (soft gas)",
        "fixed time step (initial step for dop853)",
    ),
    key(
        "integrator.alpha0",
        Chain,
        Ty::Choice(&["3/20", "3/16"]),
        "3/20",
        "Gear corrector α0: 3/20 for position-only forces (thesis), 3/16 for velocity-dependent",
    ),
    key(
        "integrator.tolerance",
        Chain,
        Ty::Float {
            min: 0.0,
            min_open: true,
            max: 1.0,
            max_open: true,
        },
        "1e-9",
        "relative tolerance of dop853",
    ),
    key(
        "integrator.impact",
        Chain,
        Ty::Effect,
        "off",
        "small steps through the first impact, then the main dt",
    ),
    key(
        "integrator.impact.until",
        Chain,
        pos(),
        "(required)",
        "simulated time spent at the small step",
    ),
    key(
        "integrator.impact.dt",
        Chain,
        pos(),
        "(required)",
        "the small step",
    ),
    key(
        "integrator.active_region",
        Chain,
        Ty::Bool,
        "true",
        "integrate only the grains the pulse has reached (bit-identical to all grains)",
    ),
    key(
        "gas.grains",
        Gas,
        count(2, MAX_GRAINS),
        "(required)",
        "number of grains N",
    ),
    key(
        "gas.length",
        Gas,
        pos(),
        "= gas.grains (density 1)",
        "length L of the segment [0, L]",
    ),
    key(
        "gas.t0",
        Gas,
        pos(),
        "the thesis': π/√(2 − γ²) (M), 2π/√(8 − γ²) (D), π/√2 (elastic)",
        "contact duration: the soft engine's contacts get stiffer (s², s = t0_thesis/t0) at fixed γ·t0; the event engine's maps do not change",
    ),
    key(
        "effects.dissipation",
        Both,
        Ty::Effect,
        "off (elastic)",
        "gas: viscous collisions; chain: damped contacts f = max(0, F(d) + γ g(d) ḋ)",
    ),
    key(
        "effects.dissipation.model",
        Both,
        Ty::Choice(&[
            "momentum-conserving",
            "momentum-dissipating",
            "viscous",
            "kuwabara-kono",
        ]),
        "(required)",
        "gas: model M (damping on relative velocity) or model D (on absolute velocities); chain: viscous (g = 1) or kuwabara-kono (g = d^{1/2})",
    ),
    key(
        "effects.dissipation.gamma",
        Both,
        Ty::Float {
            min: 0.0,
            min_open: false,
            max: CHAIN_GAMMA_MAX,
            max_open: false,
        },
        "(required)",
        "damping γ (gas model M: 0 < γ < √2, model D: 0 < γ < 2√2; chain: 0 ≤ γ ≤ 1e3, 0 = conservative forces through the damped kernels)",
    ),
    key(
        "effects.walls",
        Gas,
        Ty::Effect,
        "off (hard elastic walls)",
        "thermal walls at both ends",
    ),
    key(
        "effects.walls.kind",
        Gas,
        Ty::Choice(&["flux-weighted", "gaussian"]),
        "flux-weighted",
        "re-emission law; gaussian is the known wrong one, for contrast",
    ),
    key(
        "effects.walls.t_left",
        Gas,
        pos(),
        "(required)",
        "temperature of the left wall (x = 0)",
    ),
    key(
        "effects.walls.t_right",
        Gas,
        pos(),
        "(required)",
        "temperature of the right wall (x = L)",
    ),
    key(
        "initial.temperature",
        Gas,
        pos(),
        "1",
        "initial temperature of the gas (Maxwellian velocities)",
    ),
    key(
        "initial.placement",
        Gas,
        Ty::Choice(&["random", "lattice"]),
        "random",
        "initial positions: uniform random or evenly spaced",
    ),
    key(
        "run.t_end",
        Both,
        pos(),
        "(chain: required)",
        "simulated time to stop at",
    ),
    key(
        "run.collisions",
        Gas,
        count(1, MAX_EVENTS),
        "none",
        "gas: stop after this many collisions (alternative to run.t_end)",
    ),
    key(
        "run.seed",
        Both,
        count(0, i64::MAX),
        "1",
        "random seed (same scene + seed = bit-identical frames)",
    ),
    key(
        "run.allow_long",
        Both,
        Ty::Bool,
        "false",
        "run even when the estimate is beyond 1e12 steps or events (`run --allow-long`)",
    ),
    key(
        "record.every",
        Both,
        count(1, MAX_EVENTS),
        "1",
        "record every k-th step or event",
    ),
    key(
        "record.keyframe_every",
        Both,
        count(1, MAX_EVENTS),
        "chain 10·N, gas 100·N (both ≥ 10000)",
        "full-state keyframe every this many steps or events",
    ),
    key(
        "observe.fit_skip",
        Chain,
        count(0, MAX_GRAINS),
        "min(20, N/5)",
        "grains skipped at the struck end before the pulse-speed fit",
    ),
    key(
        "observe.fit_tail",
        Chain,
        count(0, MAX_GRAINS),
        "min(10, N/10)",
        "grains left out at the far end of the fit",
    ),
    key(
        "observe.local_window",
        Chain,
        count(2, MAX_GRAINS),
        "10",
        "window (grains) of the local pulse speed under gravity",
    ),
    key(
        "observe.snapshots",
        Chain,
        Ty::FloatList {
            min: 0.0,
            max_len: MAX_SNAPSHOTS,
        },
        "[]",
        "times at which grain momenta are snapshotted",
    ),
    key(
        "observe.bins",
        Gas,
        count(1, MAX_BINS),
        "20",
        "bins of the temperature and density profiles",
    ),
    key(
        "observe.warmup_fraction",
        Gas,
        Ty::Float {
            min: 0.0,
            min_open: false,
            max: 1.0,
            max_open: true,
        },
        "0.25",
        "fraction of the run discarded before steady-state averages",
    ),
    key(
        "observe.sample_dt",
        Gas,
        pos(),
        "L / (50 √T_max)",
        "sampling interval of profiles and ⟨ρ²⟩",
    ),
];

/// Tables that only group keys (always allowed, never effects).
pub const GROUPS: &[&str] = &[
    "chain",
    "gas",
    "effects",
    "integrator",
    "initial",
    "run",
    "record",
    "observe",
];

pub fn find(key: &str) -> Option<&'static KeyDef> {
    KEYS.iter().find(|k| k.key == key)
}
