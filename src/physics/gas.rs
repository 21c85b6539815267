//! The viscous granular gas between two thermal walls (PHYSICS.md §1): `GasSim`, one entry
//! point over an event-driven engine (instantaneous maps, specialised per collision model) and
//! a time-stepped soft-contact engine, with the same ledger, summary and restartable state.

pub mod bits;
mod check;
pub mod collapse;
pub mod common;
pub mod ensemble;
pub mod event;
pub mod heap;
pub mod ledger;
pub mod maps;
pub mod observe;
pub mod params;
pub mod soft;
pub mod summary;
pub mod walls;

pub use ensemble::{EnsembleSummary, Stat, ensemble};
pub use ledger::Ledger;
pub use summary::GasSummary;

use common::Common;
use event::{EventEngine, EventState};
use maps::{Elastic, ModelD, ModelM};
use params::{DissipationModel, GasEngine, GasObserve, GasParams};
use serde::{Deserialize, Serialize};
use soft::{SoftEngine, SoftState};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum EventKind {
    /// Grains `left` and `left + 1` collided.
    Collision {
        left: usize,
    },
    WallLeft,
    WallRight,
    /// One time step of the soft engine.
    Step,
    /// Nothing can happen any more (every grain at rest or separating forever); time unchanged.
    Idle,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Event {
    pub kind: EventKind,
    pub time: f64,
}

/// Everything needed to continue a run bit-exactly (floats stored as IEEE bits).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GasState {
    pub common: Common,
    /// γ as steered (None = elastic).
    #[serde(with = "bits")]
    pub gamma: Option<f64>,
    pub event: Option<EventState>,
    pub soft: Option<SoftState>,
}

#[derive(Clone, Debug)]
enum Engine {
    Elastic(EventEngine<Elastic>),
    M(EventEngine<ModelM>),
    D(EventEngine<ModelD>),
    Soft(SoftEngine),
}

macro_rules! each {
    ($self:expr, $e:ident => $body:expr) => {
        match &$self.engine {
            Engine::Elastic($e) => $body,
            Engine::M($e) => $body,
            Engine::D($e) => $body,
            Engine::Soft($e) => $body,
        }
    };
    (mut $self:expr, $e:ident => $body:expr) => {
        match &mut $self.engine {
            Engine::Elastic($e) => $body,
            Engine::M($e) => $body,
            Engine::D($e) => $body,
            Engine::Soft($e) => $body,
        }
    };
}

/// A granular-gas simulation. Stepping cannot fail.
#[derive(Clone, Debug)]
pub struct GasSim {
    engine: Engine,
    gamma: Option<f64>,
    /// For the diluteness ratio: the scene's parameters (t0, model) and its grain count.
    params: GasParams,
}

impl GasSim {
    /// A fresh run from `seed`. `t_end` (if known) sets the observables' block width; the run
    /// itself is driven by `step` / `run_until`.
    pub fn new(gas: &GasParams, observe: &GasObserve, seed: u64, t_end: Option<f64>) -> GasSim {
        let (mut c, x, v) = Common::new(gas, observe, seed, t_end);
        let gamma = gas.dissipation.map(|d| d.gamma);
        let engine = match gas.engine {
            GasEngine::Soft => Engine::Soft(SoftEngine::new(gas, x, v, c)),
            GasEngine::Event => {
                c.e_kin0 = 0.5 * ledger::sum(v.iter().map(|v| v * v));
                match gas.dissipation {
                    None => Engine::Elastic(EventEngine::new(Elastic, x, v, c)),
                    Some(d) => match d.model {
                        DissipationModel::MomentumConserving => {
                            Engine::M(EventEngine::new(ModelM::new(d.gamma), x, v, c))
                        }
                        DissipationModel::MomentumDissipating => {
                            Engine::D(EventEngine::new(ModelD::new(d.gamma), x, v, c))
                        }
                    },
                }
            }
        };
        GasSim {
            engine,
            gamma,
            params: gas.clone(),
        }
    }

    /// Continue from a stored state (same `gas` and `observe` as the run that produced it).
    pub fn from_state(gas: &GasParams, _observe: &GasObserve, s: &GasState) -> GasSim {
        let mut c = s.common.clone();
        c.obs.restore();
        let engine = match (&s.event, &s.soft) {
            (_, Some(soft)) => Engine::Soft(SoftEngine::from_state(gas, s.gamma, soft, c)),
            (Some(ev), None) => match (gas.dissipation.map(|d| d.model), s.gamma) {
                (Some(DissipationModel::MomentumConserving), Some(g)) => {
                    Engine::M(EventEngine::from_state(ModelM::new(g), ev, c))
                }
                (Some(DissipationModel::MomentumDissipating), Some(g)) => {
                    Engine::D(EventEngine::from_state(ModelD::new(g), ev, c))
                }
                _ => Engine::Elastic(EventEngine::from_state(Elastic, ev, c)),
            },
            (None, None) => panic!("gas state holds neither engine"),
        };
        GasSim {
            engine,
            gamma: s.gamma,
            params: gas.clone(),
        }
    }

    pub fn state(&self) -> GasState {
        let (common, event, soft) = match &self.engine {
            Engine::Elastic(e) => (e.c.clone(), Some(e.state()), None),
            Engine::M(e) => (e.c.clone(), Some(e.state()), None),
            Engine::D(e) => (e.c.clone(), Some(e.state()), None),
            Engine::Soft(e) => (e.c.clone(), None, Some(e.state())),
        };
        GasState {
            common,
            gamma: self.gamma,
            event,
            soft,
        }
    }

    /// One event (event engine) or one time step (soft engine).
    pub fn step(&mut self) -> Event {
        self.step_before(f64::INFINITY)
    }

    /// One event that never passes `t_end`: where the next event lies beyond it, the clock
    /// is brought to `t_end` instead (one `Step`, the last free flight cut there). The soft
    /// engine's steps land on n·dt and stop at the last one not past `t_end` (`reached`).
    pub fn step_before(&mut self, t_end: f64) -> Event {
        match &mut self.engine {
            Engine::Elastic(e) => e.step(t_end),
            Engine::M(e) => e.step(t_end),
            Engine::D(e) => e.step(t_end),
            Engine::Soft(e) => e.step(),
        }
    }

    /// Has the clock reached `t_end`? The soft engine's clock is n·dt: it has reached `t_end`
    /// when one more step would pass it (so a run ends at or within one step before it).
    pub fn reached(&self, t_end: f64) -> bool {
        match &self.engine {
            Engine::Soft(e) => e.next_passes(t_end),
            _ => self.time() >= t_end,
        }
    }

    /// Up to `max` steps, exactly as that many `step` calls would go, stopping before a step
    /// once the clock has reached `t_end` or the count `collisions` (`f64::INFINITY` and
    /// `u64::MAX` switch a bound off): (steps taken, idle = nothing can happen any more).
    pub fn advance(&mut self, max: u64, t_end: f64, collisions: u64) -> (u64, bool) {
        match &mut self.engine {
            Engine::Elastic(e) => e.advance(max, t_end, collisions),
            Engine::M(e) => e.advance(max, t_end, collisions),
            Engine::D(e) => e.advance(max, t_end, collisions),
            Engine::Soft(e) => {
                let mut k = 0;
                while k < max && !e.next_passes(t_end) && e.c.collisions < collisions {
                    e.step();
                    k += 1;
                }
                (k, false)
            }
        }
    }

    /// Run until simulated time `t_end` and/or until `collisions` collisions in total, whichever
    /// comes first (both `None`: returns at once). With a `t_end`, the clock ends exactly there
    /// unless the collision count stopped it first.
    pub fn run_until(&mut self, t_end: Option<f64>, collisions: Option<u64>) {
        each!(mut self, e => e.run_until(t_end, collisions))
    }

    fn common(&self) -> &Common {
        each!(self, e => &e.c)
    }

    pub fn time(&self) -> f64 {
        self.common().time
    }
    pub fn events(&self) -> u64 {
        self.common().events
    }
    pub fn collisions(&self) -> u64 {
        self.common().collisions
    }
    pub fn wall_hits(&self) -> u64 {
        self.common().wall_hits
    }

    pub fn ledger(&self) -> Ledger {
        each!(self, e => e.ledger())
    }

    /// The cumulative wall and dissipation energies in O(1) (the ledger without the kinetic
    /// energy): `[inj_left, abs_left, inj_right, abs_right, dis]`, for per-event records.
    pub fn accounts(&self) -> [f64; 5] {
        let a = &self.common().acc;
        [
            a.inj_left.value(),
            a.abs_left.value(),
            a.inj_right.value(),
            a.abs_right.value(),
            a.dis.value(),
        ]
    }

    /// Change the wall temperatures from now on (no-op for hard walls).
    pub fn set_wall_temperatures(&mut self, t_left: f64, t_right: f64) {
        each!(mut self, e => if let walls::WallSet::Thermal { t_left: l, t_right: r, .. } = &mut e.c.walls {
            *l = t_left;
            *r = t_right;
        })
    }

    /// Change γ from now on (no-op for an elastic scene, which has no dissipation code).
    pub fn set_gamma(&mut self, gamma: f64) {
        if self.gamma.is_none() {
            return;
        }
        self.gamma = Some(gamma);
        match &mut self.engine {
            Engine::Elastic(_) => {}
            Engine::M(e) => e.set_gamma(gamma),
            Engine::D(e) => e.set_gamma(gamma),
            Engine::Soft(e) => e.set_gamma(gamma),
        }
    }

    /// 64-bit hash of the full state bits (grains, clocks, heap, RNG, accounts, counters).
    pub fn digest(&self) -> u64 {
        let mut d = bits::Digest::default();
        self.gamma.inspect(|&g| d.f(g));
        each!(self, e => { e.c.digest(&mut d); e.digest(&mut d) });
        d.finish()
    }

    pub fn positions(&self) -> Vec<f64> {
        each!(self, e => e.positions())
    }
    pub fn velocities(&self) -> Vec<f64> {
        each!(self, e => e.velocities())
    }
    /// Positions and velocities of at most `points` grains spread evenly over the gas
    /// (grain ⌊k·N/m⌋ for k < m; grains keep their order on the line): O(points), for views
    /// that cannot show more.
    pub fn sampled(&self, points: usize) -> (Vec<f64>, Vec<f64>) {
        let n = each!(self, e => e.grain_count());
        let m = points.min(n);
        (0..m).map(|k| each!(self, e => e.grain(k * n / m))).unzip()
    }

    /// The contact duration in force: the scene's `gas.t0`, or the thesis' value for the
    /// current (possibly steered) γ.
    pub fn contact_time(&self) -> f64 {
        let d = match (self.params.dissipation, self.gamma) {
            (Some(d), Some(gamma)) => Some(params::Dissipation { gamma, ..d }),
            _ => None,
        };
        self.params
            .t0
            .unwrap_or_else(|| params::unit_contact_time(d))
    }

    pub fn summary(&self) -> GasSummary {
        let mut s = self.bare_summary();
        s.t0 = self.contact_time();
        let rate = if s.window > 0.0 {
            s.collision_rate
        } else if s.time > 0.0 {
            s.collisions as f64 / s.time
        } else {
            0.0
        };
        if rate > 0.0 {
            let tau = self.params.grains as f64 / (2.0 * rate);
            s.tau_free = Some(tau);
            s.diluteness = Some(s.t0 / tau);
        }
        s
    }

    fn bare_summary(&self) -> GasSummary {
        match &self.engine {
            Engine::Elastic(e) => summary::summarize("event", &e.c, e.ledger(), None),
            Engine::M(e) => summary::summarize("event", &e.c, e.ledger(), Some(&e.collapse)),
            Engine::D(e) => summary::summarize("event", &e.c, e.ledger(), Some(&e.collapse)),
            Engine::Soft(e) => summary::summarize("soft", &e.c, e.ledger(), None),
        }
    }
}
