//! From a speed or an energy to the wave: the amplitude whose exact solitary wave has a
//! given speed or carries a given energy (secant iterations in log–log coordinates).

use super::{Precision, WaveError, check, measure, quick, quick_from};

/// The amplitude whose wave has speed `c`: secant iteration in (ln A, ln(c² − c0²)), which
/// is close to a straight line (slope 1/2 for the 3/2 power, 5 for the 6th, 1 for weak
/// pulses under precompression).
pub fn amplitude_for_speed(b: f64, delta: f64, c: f64) -> Result<f64, WaveError> {
    let law = check(b, delta)?;
    let c0 = law.c02.sqrt();
    if !(c.is_finite() && c > c0 && c * c - law.c02 > 0.0) {
        return Err(WaveError::Speed(c, c0));
    }
    let target = (c * c - law.c02).ln();
    let y = |amp: f64| -> Result<f64, WaveError> {
        let s = quick(&law, amp)?.0;
        Ok((s * s - law.c02).ln())
    };
    secant(
        target,
        y,
        if delta > 0.0 { 1.0 } else { 0.5 },
        {
            let kdv = 3.0 * (c * c - law.c02) / law.f2;
            if delta > 0.0 && kdv < delta {
                kdv
            } else {
                (c / 0.9055).powi(4).min(1.0)
            }
        },
        1e-15,
    )
}

/// ln A such that y(A) = target, y increasing in ln A, slope guess `k0`, start `a0`.
fn secant(
    target: f64,
    y: impl Fn(f64) -> Result<f64, WaveError>,
    k0: f64,
    a0: f64,
    tol: f64,
) -> Result<f64, WaveError> {
    secant_slope(target, y, k0, a0, tol, &std::cell::Cell::new(k0))
}

/// As `secant`, leaving in `last_slope` the last secant slope (a start for a neighbour).
fn secant_slope(
    target: f64,
    y: impl Fn(f64) -> Result<f64, WaveError>,
    k0: f64,
    a0: f64,
    tol: f64,
    last_slope: &std::cell::Cell<f64>,
) -> Result<f64, WaveError> {
    let mut x0 = a0.ln();
    let mut y0 = y(x0.exp())?;
    let mut x1 = x0 + (target - y0) / k0;
    for _ in 0..60 {
        let y1 = y(x1.exp())?;
        if (y1 - target).abs() <= tol || x1 == x0 {
            return Ok(x1.exp());
        }
        let slope = ((y1 - y0) / (x1 - x0)).clamp(0.05, 20.0);
        last_slope.set(slope);
        let step = ((target - y1) / slope).clamp(-3.0, 3.0);
        if step.abs() <= tol * x1.abs().max(1.0) {
            // within tolerance: keep the point last evaluated (its wave is at hand)
            return Ok(x1.exp());
        }
        x0 = x1;
        y0 = y1;
        x1 += step;
    }
    Ok(x1.exp())
}

/// The amplitude whose wave carries energy `e`, and that wave's speed (for a prediction from
/// the kick): secant in (ln A, ln E) on grids of precision `p`.
pub fn for_energy(b: f64, delta: f64, e: f64, p: Precision) -> Result<(f64, f64), WaveError> {
    for_energy_warm(b, delta, e, p, &mut None, &mut None)
}

/// A converged grid profile (u on its grid, amplitude, box length) to start the next solve
/// from: along a column the waves of neighbouring loads differ little.
pub type Warm = Option<(Vec<f64>, f64, usize)>;

/// As `for_energy`, starting the iteration from `warm` (left holding the last wave solved)
/// and the secant from `guess` = (amplitude, slope d ln E / d ln A) when given; the slope
/// found is left in `guess`.
pub fn for_energy_warm(
    b: f64,
    delta: f64,
    e: f64,
    p: Precision,
    warm: &mut Warm,
    guess: &mut Option<(f64, f64)>,
) -> Result<(f64, f64), WaveError> {
    let law = check(b, delta)?;
    if !(e.is_finite() && e > 0.0) {
        return Err(WaveError::Amplitude(e));
    }
    let target = e.ln();
    let last = std::cell::Cell::new((f64::NAN, f64::NAN));
    let cell: std::cell::RefCell<Warm> = std::cell::RefCell::new(warm.take());
    let y = |amp: f64| -> Result<f64, WaveError> {
        let prev = cell.borrow_mut().take();
        let (w, length) = quick_from(
            &law,
            amp,
            p,
            prev.as_ref().map(|(u, a, l)| (&u[..], *a, *l)),
        )?;
        last.set((amp, w.c2.sqrt()));
        let e = measure::measure(&law, w.c2, amp, &w.u, p.per_grain_at(length)).energy;
        *cell.borrow_mut() = Some((w.u, amp, length));
        Ok(e.ln())
    };
    // E ∝ A^{5/2} (3/2 power), A^7 (6th), A^{3/2} (weak KdV pulses under precompression).
    let (k0, a0) = if delta > 0.0 {
        // weak-pulse start: E ≈ (4/3) c0³ A^{3/2} / √F''(δ) (KdV soliton, both energies)
        let kdv = (e * law.f2.sqrt() / (4.0 / 3.0 * law.c02.powf(1.5))).powf(2.0 / 3.0);
        (1.5, kdv.min(0.7 * e.powf(0.4) / 0.5f64.powf(0.4)))
    } else {
        (2.5, 0.7)
    };
    let (a0, k0) = guess
        .filter(|(a, k)| a.is_finite() && *a > 0.0 && k.is_finite() && *k > 0.0)
        .unwrap_or((a0, k0));
    let slope = std::cell::Cell::new(k0);
    let amp = secant_slope(target, y, k0, a0, p.energy_tol(), &slope);
    if let Ok(a) = amp {
        *guess = Some((a, slope.get()));
    }
    let (a_last, c_last) = last.get();
    let out = match amp {
        Ok(amp) if a_last == amp => Ok((amp, c_last)),
        Ok(amp) => {
            let prev = cell.borrow_mut().take();
            quick_from(
                &law,
                amp,
                p,
                prev.as_ref().map(|(u, a, l)| (&u[..], *a, *l)),
            )
            .map(|(w, length)| {
                let c = w.c2.sqrt();
                *cell.borrow_mut() = Some((w.u, amp, length));
                (amp, c)
            })
        }
        Err(e) => Err(e),
    };
    *warm = cell.into_inner();
    out
}
