//! The chain ledger's exact-wave lines (PHYSICS.md §4): the pulse speed predicted from the
//! scene alone (`physics::wave::predict`: a formation run in a co-moving window, continued by
//! the exact wave of the settled amplitude; fitted over the same grains as the pulse speed), and the simulated pulse against the
//! exact wave of its own energy once it has formed (grain ≥ `chain_wave::FORMED`).
//!
//! Both are solved in a few ms and cached: the prediction per scene, the pulse comparison
//! per snapshot (only from a snapshot holding every grain: a decimated one has no contacts
//! to sum the pulse's energy over).

use super::live::LiveState;
use super::series::num;
use crate::physics::wave::compare;
use crate::run::chain_wave::{self, FORMED};
use std::cell::RefCell;

type Row = (&'static str, Option<String>);

thread_local! {
    static PREDICTED: RefCell<Option<([u64; 5], Option<f64>)>> = const { RefCell::new(None) };
    static VS_WAVE: RefCell<Option<(u64, Option<f64>)>> = const { RefCell::new(None) };
}

/// Signed relative difference in per cent, short enough for an 80-column ledger.
fn percent(a: f64, b: f64) -> String {
    let r = 100.0 * (a - b) / b;
    if !r.is_finite() {
        "–".into()
    } else if r.abs() >= 0.01 || r == 0.0 {
        format!("{r:+.2} %")
    } else {
        format!("{r:+.1e} %")
    }
}

/// The predicted speed of the scene's chain (cached per scene).
pub fn predicted_speed(s: &LiveState) -> Option<f64> {
    let setup = s.loaded.scene.chain()?;
    let c = &setup.chain;
    let (lo, hi) = setup.observe.fit_window(c.grains);
    let delta = c.precompression.unwrap_or(0.0);
    let g = c.gravity.unwrap_or(0.0);
    let key = [
        c.b.to_bits(),
        delta.to_bits(),
        g.to_bits(),
        lo as u64,
        (hi as u64) << 32 | c.grains as u64,
    ];
    PREDICTED.with(|cell| {
        if let Some((k, v)) = *cell.borrow()
            && k == key
        {
            return v;
        }
        let v = chain_wave::predicted_speed(setup);
        *cell.borrow_mut() = Some((key, v));
        v
    })
}

/// Speed of the exact wave carrying the pulse's energy (no gravity, formed pulse, a
/// snapshot of every grain), cached per snapshot step.
fn wave_of_pulse(s: &LiveState) -> Option<f64> {
    let setup = s.loaded.scene.chain()?;
    let c = &setup.chain;
    if c.gravity.is_some() {
        return None;
    }
    let snap = &s.status.snapshot;
    let pulse = s.live("pulse_grain")? as usize;
    if pulse < FORMED || snap.positions.len() != c.grains || snap.velocities.len() != c.grains {
        return None;
    }
    VS_WAVE.with(|cell| {
        if let Some((k, v)) = *cell.borrow()
            && k == snap.index
        {
            return v;
        }
        let delta = c.precompression.unwrap_or(0.0);
        let v = compare::wave_of_pulse(c.b, delta, &snap.positions, &snap.velocities, pulse)
            .ok()
            .flatten()
            .map(|(_, speed)| speed);
        *cell.borrow_mut() = Some((snap.index, v));
        v
    })
}

/// `predicted`: the prediction and its difference from the pulse speed so far.
pub fn predicted_row(s: &LiveState) -> Row {
    let p = predicted_speed(s);
    let text = p.map(|p| match s.live("pulse_speed") {
        Some(c) => format!("{} {}", num(p), percent(p, c)),
        None => num(p),
    });
    ("predicted", text)
}

/// `vs exact wave`: the pulse speed against the exact wave of the pulse's energy.
pub fn vs_wave_row(s: &LiveState) -> Row {
    let text = match (wave_of_pulse(s), s.live("pulse_speed")) {
        (Some(w), Some(c)) => Some(percent(c, w)),
        _ => None,
    };
    ("vs exact wave", text)
}
