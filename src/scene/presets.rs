//! Built-in presets: every scene file of `sessions/`, compiled in at build time.

include!(concat!(env!("OUT_DIR"), "/presets.rs"));

#[derive(Clone, Copy, Debug)]
pub struct Preset {
    pub name: &'static str,
    pub text: &'static str,
}

/// All presets, chain ones first.
pub fn all() -> Vec<Preset> {
    PRESET_FILES
        .iter()
        .map(|(name, text)| Preset { name, text })
        .collect()
}

/// The preset opened when nothing else is named.
pub const DEFAULT_CHAIN: &str = "chain-sonic-b1e-5";
pub const DEFAULT_GAS: &str = "gas-m-3-6";

/// Look a preset up by name (with or without `.toml`, or a `sessions/` prefix).
pub fn find(spec: &str) -> Option<Preset> {
    let name = spec
        .trim_start_matches("sessions/")
        .trim_end_matches(".toml");
    let name = match name {
        "chain" => DEFAULT_CHAIN,
        "gas" => DEFAULT_GAS,
        n => n,
    };
    all().into_iter().find(|p| p.name == name)
}
