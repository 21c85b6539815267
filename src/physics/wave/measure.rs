//! What a solved grid wave gives: the grain-velocity profile, energy, momentum, and the
//! residual of the travelling-wave equation in its undifferentiated-twice form
//! c² r'' = G(u(ξ+1)) − 2G(u(ξ)) + G(u(ξ−1)) (a check of the tent-convolution form the
//! solver iterates, with the unit shifts done exactly as shifts by m grid points).

use super::fft::{C, Fft};
use super::grid::{symbol, wavenumbers};
use super::law::Law;

pub struct Measured {
    /// Velocity V(ξ) of grain k at ξ = k − ct, FFT order.
    pub velocity: Vec<f64>,
    pub energy: f64,
    pub momentum: f64,
    /// c ∫ u dξ: equals the momentum for an exact wave (c² ∫u = ∫G = c ∫V).
    pub momentum_from_strain: f64,
    /// max |c² r'' − Δ₂G| / max |Δ₂G| over the grid.
    pub residual: f64,
    /// max |u| over the outer tenth of the domain, relative to A (the tail the box cuts).
    pub tail: f64,
}

fn idx(i: isize, n: usize) -> usize {
    i.rem_euclid(n as isize) as usize
}

pub fn measure(law: &Law, c2: f64, amp: f64, u: &[f64], per_grain: usize) -> Measured {
    let n = u.len();
    let length = n / per_grain;
    let h = 1.0 / per_grain as f64;
    let c = c2.sqrt();
    let fft = Fft::new(n);
    let g: Vec<f64> = u.iter().map(|&x| law.rise(x)).collect();
    // V(ξ) = (1/c) ∫_{ξ−1}^{ξ} G: the centred unit box (symbol sinc(k/2)), shifted by m/2.
    let box1 = symbol(n, length as f64, 1);
    let mut buf: Vec<C> = g.iter().map(|&x| [x, 0.0]).collect();
    fft.run(&mut buf, false);
    for (b, s) in buf.iter_mut().zip(&box1) {
        *b = [b[0] * s, b[1] * s];
    }
    fft.run(&mut buf, true);
    let half = (per_grain / 2) as isize;
    let velocity: Vec<f64> = (0..n)
        .map(|i| buf[idx(i as isize - half, n)][0] / n as f64 / c)
        .collect();
    let energy = h * u
        .iter()
        .zip(&velocity)
        .map(|(&x, &v)| 0.5 * v * v + law.potential(x))
        .sum::<f64>();
    let momentum = h * velocity.iter().sum::<f64>();
    let momentum_from_strain = c * h * u.iter().sum::<f64>();
    // r'' spectrally.
    let k = wavenumbers(n, length as f64);
    let mut buf: Vec<C> = u.iter().map(|&x| [x, 0.0]).collect();
    fft.run(&mut buf, false);
    for (b, kk) in buf.iter_mut().zip(&k) {
        let f = -kk * kk;
        *b = [b[0] * f, b[1] * f];
    }
    fft.run(&mut buf, true);
    let m = per_grain as isize;
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    for i in 0..n {
        let ii = i as isize;
        let d2g = g[idx(ii + m, n)] - 2.0 * g[i] + g[idx(ii - m, n)];
        let lhs = c2 * buf[i][0] / n as f64;
        worst = worst.max((lhs - d2g).abs());
        scale = scale.max(d2g.abs());
    }
    let tail = (0..n)
        .filter(|&i| {
            let x = if i <= n / 2 { i } else { n - i };
            x * 10 >= n / 2 * 9
        })
        .map(|i| u[i].abs())
        .fold(0.0, f64::max)
        / amp;
    Measured {
        velocity,
        energy,
        momentum,
        momentum_from_strain,
        residual: worst / scale,
        tail,
    }
}
