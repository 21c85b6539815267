//! The end-of-run (or any-time) summary: heat bookkeeping by hot/cold wall, window rates,
//! profiles, clustering, collapse report.
//!
//! Conventions (PHYSICS.md): Q_hot = E_inj,hot − E_abs,hot, Q_cold = E_abs,cold − E_inj,cold,
//! Q_hot − Q_cold − E_dis = ΔE_kin. "Hot" is the wall with the higher temperature at the time
//! of the summary; on a tie, and for hard walls, the left wall is "hot".

use super::collapse::{Collapse, CollapseEvent};
use super::common::Common;
use super::ledger::Ledger;
use super::observe::HIST_BINS;
use serde::{Deserialize, Serialize};

/// Energy rates (per unit simulated time) over the steady-state window.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Rates {
    pub inj_hot: f64,
    pub abs_hot: f64,
    pub inj_cold: f64,
    pub abs_cold: f64,
    pub dis: f64,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Histogram {
    /// Bin edges span [v_min, v_max] uniformly; outliers are counted in the end bins.
    pub v_min: f64,
    pub v_max: f64,
    pub counts: Vec<u64>,
}

/// Cumulative energies at one instant (hot/cold as in the summary).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EnergyPoint {
    pub t: f64,
    pub e_inj_hot: f64,
    pub e_abs_hot: f64,
    pub e_inj_cold: f64,
    pub e_abs_cold: f64,
    pub e_dis: f64,
    pub e_kin: f64,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CollapseReport {
    /// Collapses detected (see `collapse.rs`).
    pub count: u64,
    /// Collisions resolved elastically by the TC rule.
    pub tc_collisions: u64,
    /// The first detected collapses in detail.
    pub events: Vec<CollapseReported>,
}

/// A detected collapse as reported (plain numbers; the engine's [`CollapseEvent`] stores
/// bit patterns for bit-exact restarts).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CollapseReported {
    pub time: f64,
    pub first_grain: usize,
    pub last_grain: usize,
    /// Collisions of the detecting grain in its window, and the time they took.
    pub collisions: u32,
    pub span: f64,
    /// collisions / span; `None` (JSON null) when they took no time at all.
    pub rate: Option<f64>,
}

impl From<&CollapseEvent> for CollapseReported {
    fn from(e: &CollapseEvent) -> Self {
        CollapseReported {
            time: e.time,
            first_grain: e.first_grain,
            last_grain: e.last_grain,
            collisions: e.collisions,
            span: e.span,
            rate: (e.span > 0.0).then(|| e.collisions as f64 / e.span),
        }
    }
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GasSummary {
    pub engine: String,
    pub time: f64,
    /// "left" or "right".
    pub hot_wall: String,
    pub t_hot: f64,
    pub t_cold: f64,
    /// Cumulative energies since t = 0.
    pub e_inj_hot: f64,
    pub e_abs_hot: f64,
    pub e_inj_cold: f64,
    pub e_abs_cold: f64,
    pub e_dis: f64,
    pub e_kin: f64,
    pub e_kin0: f64,
    /// The thesis' transmitted energy E_t = Q_hot + Q_cold − E_dis (= 2 Q_cold + ΔE_kin), cumulative.
    pub e_t: f64,
    /// Rates over the window.
    pub rates: Rates,
    /// Heat leaving the hot wall per unit time (window).
    pub q_hot: f64,
    /// Heat reaching the cold wall per unit time (window).
    pub q_cold: f64,
    /// E_t per unit time over the window (DESIGN.md's `net_flux`; ≈ 2 q_cold in a steady state).
    pub net_flux: f64,
    /// (inj − abs − dis − ΔE_kin)/inj over the whole run (see `Ledger::balance_error`).
    pub balance_error: f64,
    /// T = ⟨v²⟩ per bin, grain-weighted over the window's samples (0 where no grain was seen).
    pub temperature_profile: Vec<f64>,
    /// Mean grains per unit length per bin over the window.
    pub density_profile: Vec<f64>,
    /// ⟨ρ²⟩ = (1/B) Σ_b (n_b/Δx)² per time block: (mean sample time, block mean), whole run.
    pub rho2: Vec<(f64, f64)>,
    /// Cumulative energies at the first sample of every time block, whole run: energies vs
    /// time (thesis Figs 3.1-3.2) and the relaxation of the fluxes and E_kin from the start.
    #[serde(default)]
    pub energy_series: Vec<EnergyPoint>,
    /// ⟨ρ²⟩ averaged over the window.
    pub rho2_mean: f64,
    pub velocity_histogram: Histogram,
    pub collisions: u64,
    pub wall_hits: u64,
    /// Collisions and wall hits per unit time over the window.
    pub collision_rate: f64,
    pub wall_hit_rate: f64,
    pub collapse: CollapseReport,
    /// Contact duration t0 of the scene (`gas.t0` or the thesis' value): what the soft engine
    /// integrates, and what the event engine's instantaneous maps assume is negligible.
    #[serde(default)]
    pub t0: f64,
    /// Measured mean time between a grain's collisions, N / (2 × collision rate) (each
    /// collision involves two grains): over the window, or the whole run before the window
    /// starts; `None` (null) before the first collision.
    #[serde(default)]
    pub tau_free: Option<f64>,
    /// The diluteness ratio t0 / τ_free: ≪ 1 where the instantaneous maps hold.
    #[serde(default)]
    pub diluteness: Option<f64>,
    /// Start of the window (end of the warm-up) and its length.
    pub warmup: f64,
    pub window: f64,
    pub samples: u64,
}

/// Assemble the summary from the common state, the current ledger and the collapse tracker.
pub fn summarize(engine: &str, c: &Common, now: Ledger, collapse: Option<&Collapse>) -> GasSummary {
    let left_hot = c.walls.left_is_hot();
    let (tl, tr) = c.walls.temperatures();
    let hot = |l: &Ledger| {
        if left_hot {
            (l.e_inj_left, l.e_abs_left, l.e_inj_right, l.e_abs_right)
        } else {
            (l.e_inj_right, l.e_abs_right, l.e_inj_left, l.e_abs_left)
        }
    };
    let (ih, ah, ic, ac) = hot(&now);
    let mut s = GasSummary {
        engine: engine.to_string(),
        time: c.time,
        hot_wall: if left_hot { "left" } else { "right" }.into(),
        t_hot: tl.max(tr),
        t_cold: tl.min(tr),
        e_inj_hot: ih,
        e_abs_hot: ah,
        e_inj_cold: ic,
        e_abs_cold: ac,
        e_dis: now.e_dis,
        e_kin: now.e_kin,
        e_kin0: now.e_kin0,
        e_t: (ih - ah) + (ac - ic) - now.e_dis,
        balance_error: now.balance_error(),
        collisions: c.collisions,
        wall_hits: c.wall_hits,
        samples: c.obs.samples,
        rho2: c.obs.rho2_series(),
        energy_series: c
            .obs
            .blocks
            .iter()
            .map(|b| {
                let (ih, ah, ic, ac) = hot(&b.ledger);
                EnergyPoint {
                    t: b.t_first,
                    e_inj_hot: ih,
                    e_abs_hot: ah,
                    e_inj_cold: ic,
                    e_abs_cold: ac,
                    e_dis: b.ledger.e_dis,
                    e_kin: b.ledger.e_kin,
                }
            })
            .collect(),
        velocity_histogram: Histogram {
            v_min: -c.obs.v_max,
            v_max: c.obs.v_max,
            counts: vec![0; HIST_BINS],
        },
        temperature_profile: vec![0.0; c.obs.bins],
        density_profile: vec![0.0; c.obs.bins],
        ..Default::default()
    };
    if let Some(col) = collapse {
        s.collapse = CollapseReport {
            count: col.count,
            tc_collisions: col.tc_collisions,
            events: col.events.iter().map(CollapseReported::from).collect(),
        };
    }
    let Some(from) = c.obs.window_start(c.time) else {
        return s;
    };
    let blk = &c.obs.blocks[from];
    let w = c.time - blk.t_first;
    s.warmup = blk.t_first;
    s.window = w;
    let st = c.obs.window_stats(from);
    s.temperature_profile = st.temperature;
    s.density_profile = st.density;
    s.rho2_mean = st.rho2_mean;
    s.velocity_histogram.counts = st.hist;
    if w > 0.0 {
        let (ih0, ah0, ic0, ac0) = hot(&blk.ledger);
        s.rates = Rates {
            inj_hot: (ih - ih0) / w,
            abs_hot: (ah - ah0) / w,
            inj_cold: (ic - ic0) / w,
            abs_cold: (ac - ac0) / w,
            dis: (now.e_dis - blk.ledger.e_dis) / w,
        };
        s.q_hot = s.rates.inj_hot - s.rates.abs_hot;
        s.q_cold = s.rates.abs_cold - s.rates.inj_cold;
        s.net_flux = s.q_hot + s.q_cold - s.rates.dis;
        s.collision_rate = (c.collisions - blk.collisions) as f64 / w;
        s.wall_hit_rate = (c.wall_hits - blk.wall_hits) as f64 / w;
    }
    s
}
