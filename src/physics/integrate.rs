//! Time-stepping kernels for a 1-D nearest-neighbour chain of unit masses, shared by every
//! chain configuration: the force model comes in through [`Contacts`], monomorphised, so each
//! kernel is compiled once per contact law and preload with no per-grain branching.
//!
//! Conventions: grain k has displacement u_k and acceleration a_k = G_{k-1} − G_k, where G_j
//! is the force of contact j (between grains j and j+1); G_{-1} = 0 (free struck end) and the
//! contact right of the last grain is [`Contacts::end`]. Kernels integrate only the grains of
//! a [`Span`]; outside it grains are exactly at rest (ahead) or in exact free flight (behind),
//! and the caller guarantees the span-boundary contacts carry exactly zero force.

pub mod avec;
pub mod dop853;
pub mod gear6;
pub mod rk4;
pub mod verlet;

/// The forces of a chain's contacts, relative to its exact static state.
pub trait Contacts: Send + Sync + 'static {
    /// `g[i] = G_{j0+i}` from `u[i]`, `u[i+1]`; `u.len() == g.len() + 1`.
    fn block(&self, g: &mut [f64], u: &[f64], j0: usize);
    /// Force of contact `j` from the displacements of its two grains.
    fn contact(&self, j: usize, ul: f64, ur: f64) -> f64;
    /// Force of the contact right of the last grain (a wall); 0 for a free end.
    fn end(&self, u_last: f64) -> f64;
    /// Σ of contact potentials (relative to the static state, including the work of the
    /// external loads) over the `u.len() - 1` contacts starting at `j0`.
    fn energy(&self, u: &[f64], j0: usize) -> f64;
    /// Potential of the end (wall) contact.
    fn end_energy(&self, u_last: f64) -> f64;
    /// Potential of contact `j` at relative displacement `r = u_j − u_{j+1}`: the term
    /// [`Contacts::energy`] sums for it, bit for bit (so a caller can sum it in the same
    /// order inside another loop and get the same total).
    fn potential(&self, j: usize, r: f64) -> f64;
    /// True when an open contact exerts exactly zero force (no preload): grains that lost
    /// every contact then fly freely, which the active-region logic exploits.
    fn free_when_open(&self) -> bool;
    /// `p[i]` = [`Contacts::potential`] of contact `j0 + i` from `u[i]`, `u[i+1]`, bit for bit
    /// (a contact model may skip work it knows gives +0).
    #[inline(always)]
    fn potentials(&self, p: &mut [f64], u: &[f64], j0: usize) {
        let (ul, ur) = (&u[..p.len()], &u[1..p.len() + 1]);
        for i in 0..p.len() {
            p[i] = self.potential(j0 + i, ul[i] - ur[i]);
        }
    }
    /// Overlaps at or below this exert exactly zero force (the active region's freezing and
    /// gap-closing events use it): the law's own clamp unless the contacts raise it.
    fn floor(&self) -> f64 {
        crate::physics::chain::law::D_MIN
    }

    /// The forces depend on velocities too (damped contacts, `chain::damped`). A constant,
    /// so a conservative kernel's `if C::DAMPED` branches compile away.
    const DAMPED: bool = false;
    /// `g[i] = G_{j0+i}` from displacements `u` and velocities `w[i]·s`; returns the
    /// dissipation rate Σ (f_j − F(d_j)) ḋ_j of these contacts (≥ 0). Conservative
    /// contacts: [`Contacts::block`] and 0.
    #[inline(always)]
    fn block_v(&self, g: &mut [f64], u: &[f64], w: &[f64], s: f64, j0: usize) -> f64 {
        let _ = (w, s);
        self.block(g, u, j0);
        0.0
    }
    /// Contact `j` is closed (its overlap is above the floor, whatever force it carries),
    /// from the displacements of its two grains. Diagnostic (`chain::engine::closed`).
    fn closed(&self, j: usize, ul: f64, ur: f64) -> bool;
    /// The damping coefficient γ of damped contacts (0: none, or damped at γ = 0).
    fn damping(&self) -> f64 {
        0.0
    }
    /// [`Contacts::block_v`] with velocities `v[i] + h·a[i]` (fused, `mul_add`), made only
    /// where a contact needs them (velocity Verlet's predicted velocities).
    #[inline(always)]
    fn block_va(&self, g: &mut [f64], u: &[f64], v: &[f64], a: &[f64], h: f64, j0: usize) -> f64 {
        let _ = (v, a, h);
        self.block(g, u, j0);
        0.0
    }
    /// The end contact at the last grain's displacement and velocity: (force, rate).
    #[inline(always)]
    fn end_v(&self, u_last: f64, v_last: f64) -> (f64, f64) {
        let _ = v_last;
        (self.end(u_last), 0.0)
    }
}

/// The grains a step integrates: `lo..hi` of `n`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Span {
    pub lo: usize,
    pub hi: usize,
    pub n: usize,
}

impl Span {
    pub fn full(n: usize) -> Span {
        Span { lo: 0, hi: n, n }
    }
    /// Force of the contact right of grain `hi - 1`: the chain's end if the span reaches it,
    /// else a contact with a grain exactly at rest, which is exactly zero.
    #[inline(always)]
    pub fn right_force<C: Contacts>(&self, c: &C, u_last: f64) -> f64 {
        if self.hi == self.n {
            c.end(u_last)
        } else {
            0.0
        }
    }
}

impl Span {
    /// [`Span::right_force`] with the last grain's velocity: (force, dissipation rate).
    #[inline(always)]
    pub fn right_force_v<C: Contacts>(&self, c: &C, u_last: f64, v_last: f64) -> (f64, f64) {
        if self.hi == self.n {
            c.end_v(u_last, v_last)
        } else {
            (0.0, 0.0)
        }
    }
}

/// Cache block of the fused sweeps (grains): the block's six Gear arrays stay in L1.
pub const BLOCK: usize = 256;

/// `a[i]` = the force of contact i − 1 minus that of contact i, from the contact forces
/// `g[..a.len() − 1]` of the grains' inner contacts, with nothing left of the first grain and
/// `right` right of the last: unit-mass accelerations, a = left − right.
#[inline(always)]
pub fn net_forces(a: &mut [f64], g: &[f64], right: f64) {
    let m = a.len();
    let g = &g[..m - 1];
    let mut left = 0.0;
    for i in 0..m - 1 {
        a[i] = left - g[i];
        left = g[i];
    }
    a[m - 1] = left - right;
}

/// Accelerations `a[k]` for `k` in the span from displacements `u`, with `g` as scratch
/// (length ≥ span width). Same arithmetic as the fused sweeps: a = left − right.
#[inline(always)]
pub fn accel<C: Contacts>(c: &C, u: &[f64], a: &mut [f64], g: &mut [f64], span: Span) {
    let (lo, hi) = (span.lo, span.hi);
    let m = hi - lo;
    if m == 0 {
        return;
    }
    c.block(&mut g[..m - 1], &u[lo..hi], lo);
    let right = span.right_force(c, u[hi - 1]);
    net_forces(&mut a[lo..hi], g, right);
}

/// [`accel`] with velocities `w` (damped contacts); returns the span's dissipation rate.
/// For conservative contacts exactly [`accel`] (same bits) and 0.
#[inline(always)]
pub fn accel_v<C: Contacts>(
    c: &C,
    u: &[f64],
    w: &[f64],
    a: &mut [f64],
    g: &mut [f64],
    span: Span,
) -> f64 {
    if !C::DAMPED {
        accel(c, u, a, g, span);
        return 0.0;
    }
    let (lo, hi) = (span.lo, span.hi);
    let m = hi - lo;
    if m == 0 {
        return 0.0;
    }
    accel_slices(c, &u[lo..hi], &w[lo..hi], &mut a[lo..hi], g, lo, span)
}

/// [`accel_v`] of grains given as slices: `u`, `w` and `a` hold grains j0.., the span's
/// grains or a window of them (its end grain is `span`'s last if the window ends there: the
/// right force is `span`'s), `g` at least as long as `u` − 1.
#[inline(always)]
pub fn accel_slices<C: Contacts>(
    c: &C,
    u: &[f64],
    w: &[f64],
    a: &mut [f64],
    g: &mut [f64],
    j0: usize,
    span: Span,
) -> f64 {
    let m = u.len();
    let mut p = c.block_v(&mut g[..m - 1], u, w, 1.0, j0);
    let (right, pr) = span.right_force_v(c, u[m - 1], w[m - 1]);
    p += pr;
    net_forces(a, g, right);
    p
}

static SIMD: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(true);

/// Allow (default) or forbid the AVX2/AVX-512 variants of the kernels. Results are the same
/// bits either way (tests check it); this exists to prove that and to measure the gain.
pub fn set_simd(enabled: bool) {
    SIMD.store(enabled, std::sync::atomic::Ordering::Relaxed);
}

#[inline(always)]
pub(crate) fn simd_allowed() -> bool {
    SIMD.load(std::sync::atomic::Ordering::Relaxed)
}

/// Defines `pub fn $name` that runs `$body` compiled for AVX-512 or AVX2 when the CPU has it
/// (detected at run time), else for the baseline target. Rust never contracts a*b+c into an
/// FMA and `sqrt` is correctly rounded, so every variant produces the same bits; only the
/// vector width differs. (No `-C target-cpu=native` needed, and the binary stays portable.)
/// The function is generic over one [`Contacts`] type `<C>`, or not generic at all, and may
/// return a value.
macro_rules! dispatch_simd {
    ($(#[$m:meta])* pub fn $name:ident$(<$C:ident>)?($($arg:ident : $ty:ty),* $(,)?) $(-> $ret:ty)? $body:block) => {
        $(#[$m])*
        #[allow(clippy::too_many_arguments)]
        pub fn $name$(<$C: $crate::physics::integrate::Contacts>)?($($arg: $ty),*) $(-> $ret)? {
            #[inline(always)]
            #[allow(clippy::too_many_arguments)]
            fn body$(<$C: $crate::physics::integrate::Contacts>)?($($arg: $ty),*) $(-> $ret)? $body
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx512f,avx512vl,avx512dq,avx2,fma")]
            #[allow(clippy::too_many_arguments)]
            unsafe fn body_avx512$(<$C: $crate::physics::integrate::Contacts>)?($($arg: $ty),*) $(-> $ret)? {
                body($($arg),*)
            }
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2,fma")]
            #[allow(clippy::too_many_arguments)]
            unsafe fn body_avx2$(<$C: $crate::physics::integrate::Contacts>)?($($arg: $ty),*) $(-> $ret)? {
                body($($arg),*)
            }
            #[cfg(target_arch = "x86_64")]
            if $crate::physics::integrate::simd_allowed() {
                if std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512vl")
                    && std::arch::is_x86_feature_detected!("avx512dq")
                {
                    // SAFETY: the features were detected on this CPU.
                    return unsafe { body_avx512($($arg),*) };
                }
                if std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
                {
                    // SAFETY: the features were detected on this CPU.
                    return unsafe { body_avx2($($arg),*) };
                }
            }
            body($($arg),*)
        }
    };
}
pub(crate) use dispatch_simd;
