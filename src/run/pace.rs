//! Pacing a run in simulated time (`Command::Pace`): hold simulated time to pace × the wall
//! time since the pace was set, so a watched run lasts long enough to watch whatever its
//! step cost. The controller asks before each batch how many steps it may take, or how long
//! to wait (short slices, so it keeps answering commands).

use std::time::{Duration, Instant};

/// The longest single wait: commands are answered at least this often while pacing.
const SLICE: Duration = Duration::from_millis(3);
/// How far behind the pace a run may fall before the pace forgets it (no catch-up burst
/// after a slow stretch or a pause), in wall seconds.
const MAX_LAG_S: f64 = 0.25;

/// What the pacer allows next.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Gate {
    /// Go, taking at most this many steps in the next batch.
    Steps(u64),
    /// Ahead of the pace: sleep this long, then ask again.
    Wait(Duration),
}

#[derive(Clone, Debug)]
pub struct Pacer {
    /// Simulated time per wall second (`None` = as fast as possible).
    pace: Option<f64>,
    /// Wall instant and simulated time the pace counts from.
    mark: (Instant, f64),
    /// Simulated time per step, as last seen (the gas engine's steps are events of varying
    /// length): sizes a batch so it lands near the paced time instead of overshooting it.
    per_step: Option<f64>,
}

impl Pacer {
    pub fn new(t: f64) -> Self {
        Pacer {
            pace: None,
            mark: (Instant::now(), t),
            per_step: None,
        }
    }

    pub fn pace(&self) -> Option<f64> {
        self.pace
    }

    /// A new pace (non-positive or non-finite = as fast as possible), counted from now.
    pub fn set(&mut self, pace: Option<f64>, t: f64) {
        self.pace = pace.filter(|p| p.is_finite() && *p > 0.0);
        self.restart(t);
    }

    /// Count from now (after a pause or single steps, which must not be caught up).
    pub fn restart(&mut self, t: f64) {
        self.mark = (Instant::now(), t);
    }

    /// How far the run may go now, being at simulated time `t`.
    pub fn gate(&mut self, t: f64) -> Gate {
        let Some(pace) = self.pace else {
            return Gate::Steps(u64::MAX);
        };
        let now = Instant::now();
        let allowed = self.mark.1 + now.duration_since(self.mark.0).as_secs_f64() * pace;
        if allowed - t > MAX_LAG_S * pace {
            // The run could not keep up: pace from where it is, without a burst.
            self.mark = (now - Duration::from_secs_f64(MAX_LAG_S), t);
            return self.steps_for(MAX_LAG_S * pace);
        }
        if t >= allowed {
            let ahead = (t - allowed) / pace;
            return Gate::Wait(
                Duration::from_secs_f64(ahead).clamp(Duration::from_micros(200), SLICE),
            );
        }
        self.steps_for(allowed - t)
    }

    fn steps_for(&self, dt: f64) -> Gate {
        match self.per_step {
            Some(h) if h > 0.0 => Gate::Steps(((dt / h).ceil() as u64).max(1)),
            _ => Gate::Steps(1),
        }
    }

    /// A batch of `steps` steps moved simulated time by `dt`.
    pub fn observed(&mut self, steps: u64, dt: f64) {
        if steps > 0 && dt.is_finite() && dt > 0.0 {
            self.per_step = Some(dt / steps as f64);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_pace_never_holds_back() {
        let mut p = Pacer::new(0.0);
        assert_eq!(p.gate(1e9), Gate::Steps(u64::MAX));
        p.set(Some(0.0), 0.0);
        assert_eq!(p.pace(), None);
    }

    #[test]
    fn ahead_of_the_pace_waits_in_short_slices() {
        let mut p = Pacer::new(0.0);
        p.set(Some(1.0), 0.0);
        // 100 simulated seconds ahead at 1 t/s: wait, but never longer than a slice.
        match p.gate(100.0) {
            Gate::Wait(d) => assert!(d <= SLICE && d > Duration::ZERO),
            g => panic!("expected a wait, got {g:?}"),
        }
    }

    #[test]
    fn batches_are_sized_from_the_step_length() {
        let mut p = Pacer::new(0.0);
        p.set(Some(1.0), 0.0);
        p.observed(10, 0.01);
        // Far behind: the lag is forgiven down to MAX_LAG_S of pace = 0.25 t = 250 steps.
        match p.gate(-1000.0) {
            Gate::Steps(n) => assert!((250..=251).contains(&n), "{n}"),
            g => panic!("expected steps, got {g:?}"),
        }
    }
}
