//! Text snapshots under tests/snapshots: a test compares what it printed with the stored
//! file; `UPDATE_SNAPSHOTS=1` writes the files instead. A missing file fails (so a snapshot
//! that was never committed cannot pass by writing itself).

pub fn check(name: &str, got: &str) {
    let path = format!("{}/tests/snapshots/{name}.txt", env!("CARGO_MANIFEST_DIR"));
    if std::env::var_os("UPDATE_SNAPSHOTS").is_some() {
        std::fs::write(&path, got).unwrap();
        return;
    }
    match std::fs::read_to_string(&path) {
        Ok(want) => assert!(
            want == got,
            "snapshot {name} differs:\n--- want\n{want}\n--- got\n{got}"
        ),
        Err(e) => panic!(
            "snapshot {path} cannot be read ({e}); run with UPDATE_SNAPSHOTS=1 to write it\n--- got\n{got}"
        ),
    }
}
