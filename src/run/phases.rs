//! Where a run's wall time went: the wall seconds and steps (events) of each tenth of the run
//! (of its simulated time, or of its collisions), read off between batches in O(1), so a run
//! that slows down as it goes says so in its summary (`phases`), headless or in the TUI.

use std::time::Instant;

/// Tenths of a run.
const PARTS: usize = 10;

pub struct Phases {
    start: Instant,
    /// The last observation: (fraction done, index, wall seconds).
    last: (f64, u64, f64),
    /// Wall seconds and index at each tenth passed so far (interpolated between batches).
    marks: Vec<(f64, f64)>,
}

impl Phases {
    pub fn new(start: Instant, index: u64, fraction: f64) -> Phases {
        let f = if fraction.is_finite() { fraction } else { 0.0 };
        Phases {
            start,
            last: (f, index, 0.0),
            marks: vec![(0.0, index as f64)],
        }
    }

    /// The run is `fraction` done at step `index` now.
    pub fn observe(&mut self, fraction: Option<f64>, index: u64) {
        let Some(f) = fraction.filter(|f| f.is_finite()) else {
            return;
        };
        let now = self.start.elapsed().as_secs_f64();
        let (f0, i0, w0) = self.last;
        while self.marks.len() <= PARTS {
            let b = self.marks.len() as f64 / PARTS as f64;
            // A tenth is passed when the run reaches it (its last one: when it ends).
            if f < b - 1e-12 {
                break;
            }
            let x = if f > f0 {
                ((b - f0) / (f - f0)).clamp(0.0, 1.0)
            } else {
                1.0
            };
            let i = i0 as f64 + x * (index as f64 - i0 as f64);
            self.marks.push((w0 + x * (now - w0), i));
        }
        self.last = (f, index, now);
    }

    /// `{"of", "wall_s": [...], "steps": [...], "last_over_first"}` for the tenths passed
    /// (`last_over_first`: wall time per step of the last tenth over that of the first, once
    /// the run has passed all ten), or None before the first.
    pub fn json(&self, of: &str) -> Option<serde_json::Value> {
        if self.marks.len() < 2 {
            return None;
        }
        let parts = self.marks.windows(2);
        let wall: Vec<f64> = parts.clone().map(|w| w[1].0 - w[0].0).collect();
        let steps: Vec<f64> = parts.map(|w| (w[1].1 - w[0].1).round()).collect();
        let per = |k: usize| wall[k] / steps[k].max(1.0);
        let ratio = (wall.len() == PARTS).then(|| per(PARTS - 1) / per(0));
        Some(serde_json::json!({
            "of": of,
            "wall_s": wall,
            "steps": steps,
            "last_over_first": ratio,
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Steps at a constant rate in fraction, observed in uneven batches: each tenth gets a
    /// tenth of the steps, the marks interpolated between batches.
    #[test]
    fn tenths_are_interpolated_between_batches() {
        let mut p = Phases::new(Instant::now(), 0, 0.0);
        let mut i = 0u64;
        for batch in [7u64, 130, 3, 260, 1, 599] {
            i += batch;
            p.observe(Some(i as f64 / 1000.0), i);
        }
        let j = p.json("t").expect("ten tenths");
        let steps: Vec<f64> = serde_json::from_value(j["steps"].clone()).unwrap();
        assert_eq!(steps, vec![100.0; 10]);
        assert!(j["last_over_first"].is_number() || j["last_over_first"].is_null());
        // Half way: five tenths, no ratio yet.
        let mut q = Phases::new(Instant::now(), 0, 0.0);
        q.observe(Some(0.55), 55);
        let j = q.json("t").unwrap();
        assert_eq!(j["steps"].as_array().unwrap().len(), 5);
        assert!(j["last_over_first"].is_null());
        assert!(Phases::new(Instant::now(), 0, 0.0).json("t").is_none());
    }
}
