//! Choosing the engine: the method's arrays for N grains, and the (law × loading × damping)
//! contact model a chain's parameters ask for, monomorphised once per run.

use super::{Core, DIS_LEN, Engine, MethodState};
use crate::physics::chain::damped::{Damped, KuwabaraKono, Viscous};
use crate::physics::chain::energy::Terms;
use crate::physics::chain::law::{DoublePower, Hertz};
use crate::physics::chain::load::{Loaded, Profile, Uniform, Vacuum};
use crate::physics::chain::params::{ChainParams, DampingModel, IntegratorParams, Method};
use crate::physics::integrate::avec::AVec;
use crate::physics::integrate::dop853::{DopWork, Tol};
use crate::physics::integrate::rk4::Rk4Work;
use crate::physics::integrate::{Contacts, gear6};

fn method_state(n: usize, integ: &IntegratorParams) -> MethodState {
    let za = || AVec::zeros(n);
    let zs = |slot| AVec::zeros_staggered(n, slot);
    match integ.method {
        Method::Gear6 => MethodState::Gear {
            r: [zs(0), zs(1), zs(2), zs(3), zs(4), zs(5)],
            alpha: gear6::alphas(integ.alpha0.value()),
            fb: AVec::zeros_staggered(gear6::SCRATCH, 6),
            terms: Terms::default(),
        },
        Method::Verlet => MethodState::Verlet {
            x: zs(0),
            v: zs(1),
            a: zs(2),
        },
        Method::Rk4 => MethodState::Rk4 {
            x: za(),
            v: za(),
            w: Box::new(Rk4Work::new(n)),
        },
        Method::Dop853 => MethodState::Dop {
            x: za(),
            v: za(),
            w: Box::new(DopWork::new(n)),
            tol: Tol {
                rtol: integ.tolerance,
                atol: integ.tolerance * 1e-3,
            },
            fresh: true,
        },
    }
}

/// Builds the specialised engine: B̃ = 0 → Hertz law; loading → contact model.
pub(crate) fn build(chain: &ChainParams, integ: &IntegratorParams) -> Box<dyn Core> {
    fn with<C: Contacts>(c: C, n: usize, integ: &IntegratorParams) -> Box<dyn Core> {
        Box::new(Engine {
            dis: if C::DAMPED {
                vec![0.0; DIS_LEN]
            } else {
                vec![]
            },
            c,
            m: method_state(n, integ),
        })
    }
    fn maybe_damped<C: Loaded<L: crate::physics::chain::damped::SqrtLaw>>(
        c: C,
        chain: &ChainParams,
        integ: &IntegratorParams,
    ) -> Box<dyn Core> {
        let n = chain.grains;
        match chain.dissipation {
            None => with(c, n, integ),
            Some(d) => match d.model {
                DampingModel::Viscous => with(
                    Damped {
                        c,
                        m: Viscous,
                        gamma: d.gamma,
                    },
                    n,
                    integ,
                ),
                DampingModel::KuwabaraKono => with(
                    Damped {
                        c,
                        m: KuwabaraKono,
                        gamma: d.gamma,
                    },
                    n,
                    integ,
                ),
            },
        }
    }
    let n = chain.grains;
    let wall = chain.bottom_wall;
    // Damped contacts gate their damping at the same floor (`chain::damped`).
    let floor = if integ.unfloored_contacts {
        crate::physics::chain::law::D_MIN
    } else {
        crate::physics::chain::law::CONTACT_FLOOR
    };
    macro_rules! per_law {
        ($mk:expr) => {
            if chain.b == 0.0 {
                maybe_damped($mk(Hertz), chain, integ)
            } else {
                maybe_damped($mk(DoublePower { b: chain.b }), chain, integ)
            }
        };
    }
    match (chain.precompression, chain.gravity) {
        (_, Some(g)) => per_law!(|l| Profile::gravity(l, n, g, wall)),
        (Some(d), None) => per_law!(|l| Uniform::new(l, d, wall)),
        (None, None) => per_law!(|l| Vacuum {
            law: l,
            wall,
            floor
        }),
    }
}
