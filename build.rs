//! Compiles the preset scenes of `sessions/` into the binary, so `grainline` works anywhere.

use std::fmt::Write;

fn main() {
    // Each preset file, not the folder: recordings go to sessions/runs/ by default, and a
    // watched folder is scanned whole, so every recorded run would rebuild the crate on the
    // next `cargo run`. A new preset file is seen once build.rs or a watched file changes
    // (a fresh clone, CI, or `touch build.rs`).
    println!("cargo:rerun-if-changed=build.rs");
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("sessions");
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .expect("sessions/ exists")
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    names.sort();
    for p in &names {
        println!("cargo:rerun-if-changed={}", p.display());
    }
    let mut out = String::from(
        "/// (name, file text) of every preset in sessions/.\npub const PRESET_FILES: &[(&str, &str)] = &[\n",
    );
    for p in &names {
        let stem = p.file_stem().unwrap().to_str().unwrap();
        writeln!(
            out,
            "    ({stem:?}, include_str!({:?})),",
            p.display().to_string()
        )
        .unwrap();
    }
    out.push_str("];\n");
    let dest = std::path::Path::new(&std::env::var("OUT_DIR").unwrap()).join("presets.rs");
    std::fs::write(dest, out).unwrap();
}
