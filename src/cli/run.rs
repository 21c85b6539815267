//! `grainline run SCENE`: resolve the scene, then run it headless or in the TUI.

use super::{CliResult, Failure};
use crate::scene;

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Scene file (TOML) or preset name (`grainline scenes` lists them; `chain`, `gas` = defaults).
    pub scene: String,
    /// Override a scene key, e.g. `--set chain.grains=2000`, `--set effects.gravity.g=1e-3`
    /// (switches that effect on), `--set effects.gravity=off`. Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Print the fully resolved scene (every default filled in) and exit.
    #[arg(long)]
    pub dry_run: bool,
    /// One JSON object on stdout (progress stays on stderr).
    #[arg(long)]
    pub json: bool,
}

pub fn main(args: &RunArgs) -> CliResult {
    let loaded = scene::load(&args.scene, &args.sets).map_err(|e| Failure::Input(e.into()))?;
    for w in &loaded.warnings {
        eprintln!("warning: {w}");
    }
    if args.dry_run {
        print_resolved(&loaded.scene, args.json);
        return Ok(());
    }
    Err(Failure::Input(anyhow::anyhow!(
        "running scenes is not available in this build yet; use --dry-run"
    )))
}

/// The resolved scene as TOML, or as JSON with the same nesting as the scene file.
pub fn print_resolved(scene: &scene::Scene, json: bool) {
    let text = scene::emit::to_toml(scene);
    if json {
        let v: toml::Value = toml::from_str(&text).expect("emitted scene is valid toml");
        println!(
            "{}",
            serde_json::to_string_pretty(&v).expect("toml values serialise")
        );
    } else {
        print!("{text}");
    }
}
