//! The solitary wave of a given amplitude on one periodic grid: L grains long, m points a
//! grain (n = L·m a power of two), arrays in FFT order (index i ↔ ξ = i h, wrapped).
//!
//! Twice integrated, the travelling-wave equation is c² u = Λ * G(u), Λ the unit tent
//! (Fourier symbol S(k) = sinc²(k/2)); split G = c0² u + N(u):
//! (c² − c0² S) û = S N̂(u). Each iteration evaluates N on the grid, transforms, chooses c²
//! so that the new profile has u(0) = A exactly (a scalar equation, monotone in c²), and
//! transforms back. Dividing by c² − c0² S removes the linear part as in Petviashvili's
//! method (the radiation modes do not slow the iteration down), and fixing u(0) = A removes
//! the one growing direction (the wave's own scaling).

use super::fft::{C, Fft};
use super::law::Law;

/// What one grid solve gives.
pub struct GridWave {
    pub c2: f64,
    /// u = r − δ in FFT order.
    pub u: Vec<f64>,
    pub iterations: usize,
    /// max |u_{n+1} − u_n| / A at the end.
    pub last_change: f64,
}

/// The grid's symbol S(k) = sinc²(k/2) in FFT order, k = 2π j / L.
pub fn symbol(n: usize, length: f64, power: i32) -> Vec<f64> {
    (0..n)
        .map(|j| {
            let jj = if j <= n / 2 {
                j as f64
            } else {
                j as f64 - n as f64
            };
            let half = std::f64::consts::PI * jj / length;
            if half == 0.0 {
                1.0
            } else {
                (half.sin() / half).powi(power)
            }
        })
        .collect()
}

/// Wavenumbers k_j in FFT order (the Nyquist entry taken as +π m).
pub fn wavenumbers(n: usize, length: f64) -> Vec<f64> {
    (0..n)
        .map(|j| {
            let jj = if j <= n / 2 {
                j as f64
            } else {
                j as f64 - n as f64
            };
            2.0 * std::f64::consts::PI * jj / length
        })
        .collect()
}

const MAX_ITER: usize = 4000;

/// Solve on the grid; `None` if the iteration did not settle within MAX_ITER. `init`: a
/// profile on the same grid and its amplitude to start from (rescaled to `amp`); `tol`: the
/// change per iteration, relative to A, at which to stop.
pub fn solve(
    law: &Law,
    amp: f64,
    length: usize,
    per_grain: usize,
    init: Option<(&[f64], f64)>,
    tol: f64,
) -> Option<GridWave> {
    let n = length * per_grain;
    let h = 1.0 / per_grain as f64;
    let fft = Fft::new(n);
    let s = symbol(n, length as f64, 2);
    let c02 = law.c02;
    // Initial guess: A sech²(ξ/w) with the KdV width where it is wider than 1.5 grains.
    let w = if law.delta > 0.0 {
        (c02 / (law.f2 * amp)).sqrt().max(1.5)
    } else {
        1.5
    };
    let mut u: Vec<f64> = (0..n)
        .map(|i| {
            let x = if i <= n / 2 {
                i as f64
            } else {
                i as f64 - n as f64
            } * h;
            let ch = (x / w).cosh();
            if ch.is_finite() { amp / (ch * ch) } else { 0.0 }
        })
        .collect();
    if let Some((prev, a0)) = init
        && prev.len() == n
    {
        u = prev.iter().map(|x| x * amp / a0).collect();
    }
    let mut buf: Vec<C> = vec![[0.0, 0.0]; n];
    let mut wk = vec![0.0; n];
    let mut sgap = law.f2.min(1e300) * amp / 3.0; // c² − c0², KdV guess
    let mut best = f64::INFINITY;
    let mut since_best = 0;
    for it in 1..=MAX_ITER {
        for (b, &ui) in buf.iter_mut().zip(&u) {
            *b = [law.nonlinear(ui), 0.0];
        }
        fft.run(&mut buf, false);
        for j in 0..n {
            wk[j] = s[j] * buf[j][0];
        }
        sgap = if c02 == 0.0 {
            wk.iter().sum::<f64>() / n as f64 / amp
        } else {
            gap(&wk, &s, c02, amp, sgap)?
        };
        let c2 = c02 + sgap;
        for j in 0..n {
            buf[j] = [wk[j] / (sgap + c02 * (1.0 - s[j])), 0.0];
        }
        fft.run(&mut buf, true);
        let mut change: f64 = 0.0;
        for i in 0..n {
            // even symmetry kept exactly: average with the mirror point
            let v = 0.5 * (buf[i][0] + buf[(n - i) % n][0]) / n as f64;
            change = change.max((v - u[i]).abs());
            u[i] = v;
        }
        let rel = change / amp;
        if rel < best * 0.9 {
            best = rel;
            since_best = 0;
        } else {
            since_best += 1;
        }
        if rel <= tol || (rel <= 1e-10 && since_best >= 8) {
            return Some(GridWave {
                c2,
                u,
                iterations: it,
                last_change: rel,
            });
        }
    }
    None
}

/// s = c² − c0² > 0 with (1/n) Σ w_k / (s + c0²(1 − S_k)) = A: the left side falls from +∞
/// to 0 as s grows (it is (c² − c0² Λ*)⁻¹ applied to Λ*N ≥ 0, at ξ = 0), so a bracket and
/// Newton in ln s with bisection find the one root.
fn gap(wk: &[f64], s: &[f64], c02: f64, amp: f64, guess: f64) -> Option<f64> {
    let n = wk.len() as f64;
    let val = |g: f64| -> (f64, f64) {
        let mut v = 0.0;
        let mut d = 0.0;
        for (w, sk) in wk.iter().zip(s) {
            let den = g + c02 * (1.0 - sk);
            v += w / den;
            d -= w / (den * den);
        }
        (v / n, d / n)
    };
    let guess = if guess.is_finite() && guess > 0.0 {
        guess
    } else {
        1.0
    };
    let (mut lo, mut hi) = (guess, guess);
    let mut k = 0;
    while val(lo).0 <= amp {
        lo *= 0.5;
        k += 1;
        if k > 2000 || lo == 0.0 {
            return None;
        }
    }
    while val(hi).0 >= amp {
        hi *= 2.0;
        k += 1;
        if k > 4000 || !hi.is_finite() {
            return None;
        }
    }
    let mut g = (lo * hi).sqrt();
    for _ in 0..200 {
        let (v, d) = val(g);
        if v > amp {
            lo = g;
        } else {
            hi = g;
        }
        let mut next = g - (v - amp) / d;
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - g).abs() <= 4.0 * f64::EPSILON * g || hi - lo <= 4.0 * f64::EPSILON * hi {
            return Some(next);
        }
        g = next;
    }
    Some(g)
}
