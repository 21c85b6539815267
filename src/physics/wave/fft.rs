//! A radix-2 complex FFT, just enough for the solitary-wave solver (no FFT crate is a
//! dependency of the project, and the wave grids are powers of two by construction).

/// A complex number as (re, im).
pub type C = [f64; 2];

/// Precomputed bit reversal and twiddles for one length n = 2^p.
pub struct Fft {
    n: usize,
    rev: Vec<usize>,
    /// e^{-2πi j/n}, j < n/2.
    tw: Vec<C>,
}

impl Fft {
    /// Panics unless n is a power of two ≥ 2 (callers build grids that are).
    pub fn new(n: usize) -> Fft {
        assert!(n >= 2 && n.is_power_of_two(), "fft length {n}");
        let bits = n.trailing_zeros();
        let rev = (0..n)
            .map(|i| i.reverse_bits() >> (usize::BITS - bits))
            .collect();
        let tw = (0..n / 2)
            .map(|j| {
                let a = -2.0 * std::f64::consts::PI * j as f64 / n as f64;
                [a.cos(), a.sin()]
            })
            .collect();
        Fft { n, rev, tw }
    }

    /// In place: X_k = Σ_j x_j e^{∓2πi jk/n} (forward: −; inverse: +, unnormalised).
    pub fn run(&self, x: &mut [C], inverse: bool) {
        let n = self.n;
        assert_eq!(x.len(), n);
        for i in 0..n {
            let j = self.rev[i];
            if i < j {
                x.swap(i, j);
            }
        }
        let mut len = 2;
        while len <= n {
            let half = len / 2;
            let stride = n / len;
            for start in (0..n).step_by(len) {
                for j in 0..half {
                    let [wr, wi0] = self.tw[j * stride];
                    let wi = if inverse { -wi0 } else { wi0 };
                    let [br, bi] = x[start + j + half];
                    let t = [br * wr - bi * wi, br * wi + bi * wr];
                    let [ar, ai] = x[start + j];
                    x[start + j] = [ar + t[0], ai + t[1]];
                    x[start + j + half] = [ar - t[0], ai - t[1]];
                }
            }
            len *= 2;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_direct_sum_and_inverts() {
        let n = 16;
        let x: Vec<C> = (0..n)
            .map(|j| [(j as f64 * 0.7).sin(), (j as f64 * 0.3).cos()])
            .collect();
        let mut y = x.clone();
        let f = Fft::new(n);
        f.run(&mut y, false);
        for (k, yk) in y.iter().enumerate() {
            let mut s = [0.0, 0.0];
            for (j, xj) in x.iter().enumerate() {
                let a = -2.0 * std::f64::consts::PI * (j * k) as f64 / n as f64;
                s[0] += xj[0] * a.cos() - xj[1] * a.sin();
                s[1] += xj[0] * a.sin() + xj[1] * a.cos();
            }
            assert!((s[0] - yk[0]).abs() < 1e-12 && (s[1] - yk[1]).abs() < 1e-12);
        }
        f.run(&mut y, true);
        for (a, b) in x.iter().zip(&y) {
            assert!((a[0] - b[0] / n as f64).abs() < 1e-14);
        }
    }
}
