//! Every preset parses, validates, and re-serialises to an equal scene.

use grainline::scene::{self, presets};

#[test]
fn every_preset_round_trips() {
    let all = presets::all();
    assert!(
        all.len() >= 18,
        "expected the thesis presets, found {}",
        all.len()
    );
    for p in all {
        let a = scene::from_text(p.text, p.name, p.name, &[])
            .unwrap_or_else(|e| panic!("{}: {e}", p.name));
        let text = scene::emit::to_toml(&a.scene);
        let b = scene::from_text(&text, "emitted", "other-name", &[])
            .unwrap_or_else(|e| panic!("{}: {e}\n{text}", p.name));
        assert_eq!(
            a.scene, b.scene,
            "{} changed on round trip:\n{text}",
            p.name
        );
        // And emitting again is a fixed point.
        assert_eq!(text, scene::emit::to_toml(&b.scene));
    }
}

#[test]
fn presets_match_the_sessions_folder() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("sessions");
    let mut on_disk: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    on_disk.sort();
    let built_in: Vec<String> = presets::all().iter().map(|p| p.name.to_string()).collect();
    assert_eq!(on_disk, built_in);
}

#[test]
fn thesis_configurations_have_presets() {
    let names: Vec<&str> = presets::all().iter().map(|p| p.name).collect();
    for b in ["b1e-5", "b4", "b20"] {
        for cfg in ["sonic", "precomp", "gravity"] {
            let n = format!("chain-{cfg}-{b}");
            assert!(names.contains(&n.as_str()), "missing preset {n}");
        }
    }
    for n in [
        "gas-m-3-6",
        "gas-d-3-6",
        "gas-m-3-21",
        "gas-d-3-21",
        "gas-m-length-100",
        "gas-d-length-100",
    ] {
        assert!(names.contains(&n), "missing preset {n}");
    }
}

#[test]
fn set_switches_effects_on_and_off() {
    let p = presets::find("chain").unwrap();
    let on = scene::from_text(p.text, "p", "p", &["effects.gravity.g=1e-3".into()]).unwrap();
    let c = on.scene.chain().unwrap();
    assert_eq!(c.chain.gravity, Some(1e-3));
    assert!(c.chain.bottom_wall, "gravity implies the bottom wall");
    let off = scene::rebuild(&on.flat, "p", &["effects.gravity=off".into()]).unwrap();
    assert_eq!(off.scene.chain().unwrap().chain.gravity, None);
    let g = presets::find("gas-m-3-6").unwrap();
    let elastic = scene::from_text(g.text, "g", "g", &["effects.dissipation=off".into()]).unwrap();
    assert_eq!(elastic.scene.gas().unwrap().gas.dissipation, None);
    let model = scene::from_text(
        g.text,
        "g",
        "g",
        &["effects.dissipation.model=momentum-dissipating".into()],
    )
    .unwrap();
    assert_eq!(
        model.scene.gas().unwrap().gas.dissipation.unwrap().model,
        grainline::physics::gas::params::DissipationModel::MomentumDissipating
    );
}

#[test]
fn transport_condition_warns() {
    let g = presets::find("gas-m-3-6").unwrap();
    // γ t0 far above 1 - (3/6)^(1/1000) ≈ 6.9e-4.
    let l = scene::from_text(g.text, "g", "g", &["effects.dissipation.gamma=0.1".into()]).unwrap();
    assert!(
        l.warnings.iter().any(|w| w.contains("transport bound")),
        "{:?}",
        l.warnings
    );
    let ok = scene::from_text(g.text, "g", "g", &[]).unwrap();
    assert!(
        !ok.warnings.iter().any(|w| w.contains("transport bound")),
        "{:?}",
        ok.warnings
    );
}
