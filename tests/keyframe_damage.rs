//! A keyframe whose bytes were damaged or made by something else (a file whose chunk CRCs
//! were recomputed over damaged data, or a writer that stores none) gives an error or a
//! state that runs, never a panic: every size and index in a stored state is checked
//! against the scene before a run continues from it.

use grainline::run::engines;
use grainline::scene::{self, Scene};
use proptest::prelude::*;
use std::panic::{AssertUnwindSafe, catch_unwind};

fn scene(spec: &str, sets: &[&str]) -> Scene {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    scene::load(spec, &sets).expect("scene loads").scene
}

fn keyframe_after(scene: &Scene, steps: usize) -> Vec<u8> {
    let mut sim = engines::build(scene).unwrap();
    for _ in 0..steps {
        sim.step();
    }
    sim.keyframe()
}

/// Restores from `bytes` and, if that is accepted, runs 200 steps: Err(message) if anything
/// panicked.
fn survives(scene: &Scene, bytes: &[u8]) -> Result<bool, String> {
    catch_unwind(AssertUnwindSafe(|| match engines::restore(scene, bytes) {
        Ok(mut sim) => {
            for _ in 0..200 {
                sim.step();
            }
            true
        }
        Err(_) => false,
    }))
    .map_err(|p| {
        p.downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default()
    })
}

fn scenes() -> Vec<Scene> {
    vec![
        scene("chain", &["chain.grains=40"]),
        scene("chain", &["chain.grains=40", "integrator.method=dop853"]),
        scene("gas", &["gas.grains=30", "observe.bins=8"]),
        scene("gas-soft-m", &["gas.grains=30", "observe.bins=8"]),
        // Damped chains: their keyframes also hold the decay observers' arrays.
        scene("chain-damped-viscous-moderate", &["chain.grains=40"]),
        scene(
            "chain-damped-kk-strong",
            &[
                "chain.grains=40",
                "integrator.method=verlet",
                "integrator.dt=2e-4",
            ],
        ),
    ]
}

#[test]
fn intact_keyframes_restore_and_run() {
    for s in scenes() {
        let k = keyframe_after(&s, 500);
        assert_eq!(survives(&s, &k), Ok(true), "{}", s.name);
    }
}

#[test]
fn a_keyframe_of_another_size_is_refused_with_the_sizes() {
    let small = scene("gas", &["gas.grains=30", "observe.bins=8"]);
    let big = scene("gas", &["gas.grains=31", "observe.bins=8"]);
    let err = engines::restore(&big, &keyframe_after(&small, 100))
        .err()
        .unwrap();
    assert!(
        err.to_string()
            .contains("grain list has 30 entries, the scene needs 31"),
        "{err}"
    );
    let bins = scene("gas", &["gas.grains=30", "observe.bins=9"]);
    let err = engines::restore(&bins, &keyframe_after(&small, 100))
        .err()
        .unwrap();
    assert!(err.to_string().contains("profile bins"), "{err}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    /// Any byte changed, several at once, or the keyframe cut: no panic.
    #[test]
    fn damaged_keyframes_never_panic(which in 0usize..6, flips in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..4), cut in prop::option::of(any::<prop::sample::Index>())) {
        let s = &scenes()[which];
        let mut k = keyframe_after(s, 300);
        for (at, b) in flips {
            let i = at.index(k.len());
            k[i] = b;
        }
        if let Some(c) = cut {
            k.truncate(c.index(k.len()));
        }
        prop_assert!(survives(s, &k).is_ok(), "{}: {:?}", s.name, survives(s, &k));
    }
}
