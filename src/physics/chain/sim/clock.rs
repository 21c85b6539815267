//! Stepping to a stop, and the chain's clock: fixed-step time is a function of the step
//! count (n·dt, or the impact steps' n_i·dt_i plus (n − n_i)·dt), never a running sum, so a
//! run asked for t_end takes exactly round(t_end/dt) steps and ends at n·dt; DOP853
//! (adaptive) sums its steps.

use super::{ChainSim, Instability};
use crate::physics::chain::params::Method;

impl ChainSim {
    /// Steps to t_end: fixed-step methods exactly [`ChainSim::steps_left`] steps (so the
    /// run ends at n·dt with n = round(t_end/dt)), DOP853 until t ≥ t_end; checking the
    /// guard every `guard_every` steps (0: only at the end) and whenever a step fails to
    /// advance time. Where it pays, two steps are taken in one pass over memory (see
    /// [`ChainSim::can_fuse`]): the same bits as single steps.
    pub fn run_until(&mut self, t_end: f64, guard_every: u64) -> Result<(), Instability> {
        loop {
            match self.steps_left(t_end) {
                Some(0) => break,
                Some(k) if !self.in_impact => {
                    let end = self.steps + k;
                    while self.steps < end {
                        let room = self.steps + 2 <= end;
                        self.advance(room, guard_every)?;
                    }
                }
                Some(_) => self.advance(false, guard_every)?,
                None if self.t < t_end => {
                    let room = self.t + self.dt < t_end;
                    self.advance(room, guard_every)?;
                }
                None => break,
            }
        }
        self.check()
    }

    /// Takes up to `steps` steps with no guard checks (the caller guards), stopping early only
    /// if a step fails to advance time; returns the steps taken. The frameless loop of a run
    /// that nobody watches step by step: the trajectory of `steps` calls of `step`.
    pub fn advance_steps(&mut self, steps: u64) -> u64 {
        let (start, end) = (self.steps, self.steps + steps);
        while self.steps < end {
            let room = self.steps + 2 <= end;
            if self.advance(room, 0).is_err() {
                break;
            }
        }
        self.steps - start
    }

    /// Takes `steps` steps (guard as in [`ChainSim::run_until`]).
    pub fn run_steps(&mut self, steps: u64, guard_every: u64) -> Result<(), Instability> {
        let end = self.steps + steps;
        while self.steps < end {
            let room = self.steps + 2 <= end;
            self.advance(room, guard_every)?;
        }
        self.check()
    }

    /// Fixed-step methods: steps still to take to reach t_end, round((t_end − t_s)/dt) after
    /// the step s at which the current step size began (impact steps: its own count first).
    /// None for DOP853 and for [`IntegratorParams::schema1_frames`] (they stop at t ≥ t_end).
    pub fn steps_left(&self, t_end: f64) -> Option<u64> {
        if self.integ.method == Method::Dop853 || self.integ.schema1_frames {
            return None;
        }
        let leaving = self.in_impact && self.t >= self.integ.impact.map_or(0.0, |i| i.until);
        let (n0, dt) = if self.in_impact && !leaving {
            (0, self.dt)
        } else {
            (self.impact_steps, self.integ.dt)
        };
        let k = ((t_end - self.time_at_switch(n0)) / dt).round();
        let k = if k.is_nan() || k <= 0.0 { 0 } else { k as u64 };
        Some(n0.saturating_add(k).saturating_sub(self.steps))
    }

    /// Fixed-step time after `steps` steps, given the phase (impact or not) they end in:
    /// n·dt, or n_i·dt_i + (n − n_i)·dt after n_i impact steps. Never a running sum.
    fn time_at(&self, steps: u64, in_impact: bool) -> f64 {
        if in_impact {
            steps as f64 * self.dt
        } else {
            let n0 = self.impact_steps.min(steps);
            self.time_at_switch(n0) + (steps - n0) as f64 * self.integ.dt
        }
    }

    /// Time at which the impact steps (n0 of them) hand over to `integ.dt`.
    fn time_at_switch(&self, n0: u64) -> f64 {
        if n0 == 0 {
            0.0
        } else {
            n0 as f64 * self.integ.impact.map_or(0.0, |i| i.dt)
        }
    }

    /// Time after the step just counted in `steps` (of size `taken`).
    pub(super) fn time_after(&self, taken: f64) -> f64 {
        if self.integ.method == Method::Dop853 || self.integ.schema1_frames {
            self.t + taken
        } else {
            self.time_at(self.steps, self.in_impact)
        }
    }
}

/// Impact steps until their time, n·dt_i computed as the run computes it, reaches `until`.
pub(super) fn impact_steps((until, dt): (f64, f64)) -> u64 {
    let mut n = (until / dt).ceil().max(0.0) as u64;
    while n > 0 && (n - 1) as f64 * dt >= until {
        n -= 1;
    }
    while (n as f64 * dt) < until {
        n += 1;
    }
    n
}
