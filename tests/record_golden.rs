//! The committed recordings in tests/golden/ (made by scripts/make-golden.sh) still read and
//! verify with this binary: from their keyframes and straight from the seed. A change of the
//! file format, the reader, or the engines' bits fails here.

use grainline::record::Recording;
use std::path::Path;
use std::process::Command;

fn golden(name: &str, kind: &str, min_frames: u64) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(name);
    let rec = Recording::open(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(rec.finished(), "{name}: {:?}", rec.tail);
    assert_eq!(rec.end.as_ref().unwrap().reason, "finished");
    assert_eq!(rec.meta.kind, kind);
    assert!(rec.frames.count >= min_frames, "{name}: {:?}", rec.frames);
    assert!(
        rec.keyframes.len() >= 3,
        "{name}: {} keyframes",
        rec.keyframes.len()
    );
    for extra in [&[][..], &["--straight"]] {
        let out = Command::new(env!("CARGO_BIN_EXE_grainline"))
            .args(["verify", "--json"])
            .args(extra)
            .arg(&path)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{name} {extra:?}: {err}");
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["ok"], true, "{name} {extra:?}");
        assert_eq!(v["frames_checked"], rec.frames.count, "{name} {extra:?}");
        assert_eq!(v["last_step"], rec.frames.last_index, "{name} {extra:?}");
    }
}

#[test]
fn golden_chain_recording_verifies() {
    golden("chain-small.mcap", "chain", 3000);
}

/// A recording of schema 1 (chain time summed step by step, stop at t ≥ t_end: the
/// committed file from before schema 2) still verifies: replay uses that clock for it.
#[test]
fn golden_chain_recording_of_schema_1_still_verifies() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/chain-small-v1.mcap");
    let rec = Recording::open(&path).unwrap();
    assert_eq!(rec.schema_version, 1);
    golden("chain-small-v1.mcap", "chain", 3000);
}

/// A recording of schema 2 (sonic-vacuum contacts unfloored: open only at d ≤ D_MIN) still
/// verifies: replay runs its contacts that way. Its frames are not those of today's run of
/// the same scene (chain-small.mcap, schema 3), so the version is what makes it verify.
#[test]
fn golden_chain_recording_of_schema_2_still_verifies() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    let old = Recording::open(&dir.join("chain-small-v2.mcap")).unwrap();
    let new = Recording::open(&dir.join("chain-small.mcap")).unwrap();
    assert_eq!((old.schema_version, new.schema_version), (2, 3));
    assert_eq!(old.meta.scene_toml, new.meta.scene_toml);
    let digests = |r: &Recording| -> Vec<String> {
        r.frames().map(|f| format!("{:?}", f.unwrap())).collect()
    };
    let (a, b) = (digests(&old), digests(&new));
    assert_eq!(a.len(), b.len());
    assert!(a != b, "the floor changed no frame of the golden scene");
    golden("chain-small-v2.mcap", "chain", 3000);
}

#[test]
fn golden_gas_recording_verifies() {
    golden("gas-small.mcap", "gas", 2000);
}
