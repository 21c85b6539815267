//! What a run reports: the summary of the pulse observables and the instability error.

use super::{ChainSim, GUARD_TOLERANCE};
use crate::physics::chain::decay::{self, Decay};
use crate::physics::chain::observe::speed_fit;
use serde::Serialize;

/// The run stopped being trustworthy: non-finite numbers or an energy jump.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Instability {
    pub step: u64,
    pub time: f64,
    /// The grain with a non-finite value, else the fastest one.
    pub grain: usize,
    /// Energy at the last successful check, and now.
    pub energy_before: f64,
    pub energy_after: f64,
    pub reason: String,
}

impl std::fmt::Display for Instability {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "instability at step {} (t = {:.6}), grain {}: energy {:.9e} -> {:.9e}: {}",
            self.step, self.time, self.grain, self.energy_before, self.energy_after, self.reason
        )
    }
}

impl std::error::Error for Instability {}

/// How much of the chain was integrated.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ActiveStats {
    pub enabled: bool,
    /// First integrated grain and end of the front island.
    pub lo: usize,
    pub hi: usize,
    pub max_width: usize,
    /// Σ over steps of the grains integrated.
    pub grain_steps: u64,
    /// grain_steps / (grains × steps): the fraction of the full-chain work done.
    pub work_fraction: f64,
    /// Grains in exact free flight behind the front right now.
    pub frozen: usize,
    /// Integrated islands right now (the front one included).
    pub islands: usize,
    /// Overlaps at or below this exert no force (`chain::law::CONTACT_FLOOR` for the sonic
    /// vacuum, else the law's clamp `D_MIN`).
    pub contact_floor: f64,
    /// Bound on |E − E_unfloored|/E0 at any instant: N contacts each holding at most
    /// V(floor) (0 where the floor is the law's own clamp).
    pub floor_energy_bound: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChainSummary {
    pub grains: usize,
    pub steps: u64,
    pub time: f64,
    /// Least-squares slope of grain index vs arrival time over `fit_window`, grains/time.
    pub pulse_speed: Option<f64>,
    /// Grains [first, last) the fit may use (observe.fit_skip, N − observe.fit_tail).
    pub fit_window: (usize, usize),
    /// Grains inside the window that had an arrival time.
    pub fit_points: usize,
    /// Time of each grain's velocity maximum as the pulse first passed (None: not reached).
    pub arrival_times: Vec<Option<f64>>,
    /// (E − E0)/E0 now, and the largest |·| seen at guard checks (and now).
    pub energy_drift: f64,
    pub max_energy_drift: f64,
    /// (window centre grain, speed) over sliding windows of observe.local_window grains.
    pub local_speeds: Vec<(f64, f64)>,
    /// (t, momentum of every grain) at the first step at or after each observe.snapshots time.
    pub snapshots: Vec<(f64, Vec<f64>)>,
    pub pulse_grain: usize,
    pub max_velocity: f64,
    pub active: ActiveStats,
    /// Damped contacts only: the energy bookkeeping.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dissipation: Option<DissipationReport>,
    /// Damped contacts only: peak velocities, their decay, the pulse's energy, two waves.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub decay: Option<Decay>,
}

/// Where the energy of a damped chain went.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DissipationReport {
    pub model: &'static str,
    pub gamma: f64,
    /// Mechanical energy now (kinetic + contact potentials), and at t = 0.
    pub energy: f64,
    pub energy_initial: f64,
    /// Energy dissipated, integrated alongside the motion with the method's own order.
    pub e_dis: f64,
    /// (E(0) − E(t) − E_dis)/E(0): how well the bookkeeping closes.
    pub balance: f64,
}

impl ChainSim {
    /// Finite state and |E − E0| ≤ GUARD_TOLERANCE·E0. Costs one pass over the active region.
    pub fn guard(&self) -> Result<(), Instability> {
        self.guard_energy().map(|_| ())
    }

    fn guard_energy(&self) -> Result<f64, Instability> {
        let (e, probe) = self.energy_probe();
        if !e.is_finite() || !probe.is_finite() {
            return Err(self.instability_with(e, "non-finite state".into()));
        }
        // Damped contacts: the balance E + E_dis against E0 (E itself falls).
        let dev = (e + self.dissipated() - self.e0) / self.e0;
        if dev.abs() > GUARD_TOLERANCE {
            return Err(self.instability_with(
                e,
                format!("energy deviates by {:.3e} relative (limit {GUARD_TOLERANCE:.0e}): step too large?", dev),
            ));
        }
        Ok(e)
    }

    /// `guard` plus bookkeeping of the largest drift seen.
    pub(super) fn check(&mut self) -> Result<(), Instability> {
        let e = self.guard_energy()?;
        let dev = (e + self.dissipated() - self.e0) / self.e0;
        self.max_drift = self.max_drift.max(dev.abs());
        self.e_checked = e;
        Ok(())
    }

    pub(super) fn instability(&self, reason: String) -> Instability {
        self.instability_with(self.energy(), reason)
    }

    fn instability_with(&self, e: f64, reason: String) -> Instability {
        let scale = self.velocity_scale();
        let bad = |k: usize| {
            let v = self.core.velocity(k, scale);
            if v.is_finite() && self.core.position(k).is_finite() {
                v.abs()
            } else {
                f64::INFINITY
            }
        };
        let grain = (self.islands.iter().flat_map(|&(a, b)| a..b))
            .max_by(|&a, &b| bad(a).total_cmp(&bad(b)))
            .unwrap_or(0);
        Instability {
            step: self.steps,
            time: self.t,
            grain,
            energy_before: self.e_checked,
            energy_after: e,
            reason,
        }
    }

    pub fn summary(&self) -> ChainSummary {
        let n = self.n;
        let arrival_times = self.tracker.arrivals();
        let (first, last) = self.observe.fit_window(n);
        // The running fit (the points of `arrival_times` inside the window, in grain order).
        let (pulse_speed, fit_points, _) = self.tracker.pulse_fit();
        let w = self.observe.local_window.max(2);
        let mut local_speeds = vec![];
        if n >= w {
            for i in 0..=n - w {
                let win: Option<Vec<(f64, f64)>> = (i..i + w)
                    .map(|k| arrival_times[k].map(|t| (t, k as f64)))
                    .collect();
                if let Some(s) = win.and_then(|p| speed_fit(&p)) {
                    local_speeds.push((i as f64 + 0.5 * (w - 1) as f64, s));
                }
            }
        }
        let e = self.energy();
        let drift = (e - self.e0) / self.e0;
        let dissipation = self.damped.map(|d| DissipationReport {
            model: d.model.name(),
            gamma: d.gamma,
            energy: e,
            energy_initial: self.e0,
            e_dis: self.dissipated(),
            balance: (self.e0 - e - self.dissipated()) / self.e0,
        });
        // Damped: the largest |balance| at guard checks (the drift of E is the dissipation).
        let now = match &dissipation {
            Some(d) => d.balance.abs(),
            None => drift.abs(),
        };
        let decay = self
            .secondary
            .as_ref()
            .map(|sec| self.decay(sec, e, (first, last)));
        ChainSummary {
            decay,
            dissipation,
            grains: n,
            steps: self.steps,
            time: self.t,
            pulse_speed,
            fit_window: (first, last),
            fit_points,
            arrival_times,
            energy_drift: drift,
            max_energy_drift: self.max_drift.max(now),
            local_speeds,
            snapshots: self
                .tracker
                .snapshots
                .iter()
                .map(|s| (s.t, s.momenta.clone()))
                .collect(),
            pulse_grain: self.tracker.pulse,
            max_velocity: self.tracker.vmax,
            active: ActiveStats {
                enabled: self.integ.active_region,
                lo: self.islands.first().map_or(self.hi, |i| i.0),
                hi: self.hi,
                max_width: self.max_width,
                grain_steps: self.grain_steps,
                work_fraction: if self.steps == 0 {
                    0.0
                } else {
                    self.grain_steps as f64 / (n as f64 * self.steps as f64)
                },
                frozen: self.frozen.count,
                islands: self.islands.len(),
                contact_floor: self.core.floor(),
                floor_energy_bound: self.floor_energy_bound(),
            },
        }
    }

    /// See [`ActiveStats::floor_energy_bound`]: the law's potential just above the floor
    /// (where the floored potential is the law's), times the N contacts, over E0.
    pub fn floor_energy_bound(&self) -> f64 {
        let floor = self.core.floor();
        if floor <= crate::physics::chain::law::D_MIN {
            return 0.0;
        }
        let v = self.core.potential(0, f64::from_bits(floor.to_bits() + 1));
        self.n as f64 * v / self.e0
    }

    fn decay(&self, sec: &decay::Secondary, e: f64, (first, last): (usize, usize)) -> Decay {
        let peaks = self.tracker.peaks();
        let arrivals = self.tracker.arrivals();
        let (two_wave, secondary) = decay::two_wave(sec, &peaks, &arrivals);
        let v = self.velocities();
        let u = self.positions();
        let (a, b) = decay::leading_pulse(&v, self.tracker.pulse);
        let n = self.n;
        let mut lead: f64 = (a..=b).map(|k| 0.5 * v[k] * v[k]).sum();
        for j in a.saturating_sub(1)..b.min(n - 1) {
            lead += self.core.potential(j, u[j] - u[j + 1]);
        }
        if b == n - 1 {
            lead += self.core.end_energy(u[n - 1]);
        }
        Decay {
            amplitude_log_slope: decay::log_slope(&peaks, first, last),
            peak_velocities: peaks,
            leading_energy: lead,
            behind_energy: e - lead,
            leading_fraction: lead / self.e0,
            behind_fraction: (e - lead) / self.e0,
            leading_grains: (a + 1, b + 1),
            two_wave,
            secondary,
        }
    }
}
