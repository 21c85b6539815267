//! `grainline scenes`: the presets with one line each, or the full key reference.

use super::CliResult;
use crate::scene::{self, presets, schema};

#[derive(Debug, clap::Args)]
pub struct ScenesArgs {
    /// Print every scene key with its type, range, default and meaning instead.
    #[arg(long)]
    pub keys: bool,
    /// One JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

pub fn main(args: &ScenesArgs) -> CliResult {
    if args.keys {
        return keys(args.json);
    }
    let mut rows = Vec::new();
    for p in presets::all() {
        let loaded = scene::from_text(p.text, p.name, p.name, &[])
            .map_err(|e| anyhow::anyhow!("built-in preset {} is invalid: {e}", p.name))?;
        rows.push((
            p.name,
            loaded.scene.kind(),
            loaded.scene.description.clone(),
        ));
    }
    let files = scene_files(std::path::Path::new("sessions"));
    if args.json {
        let files: Vec<_> = files
            .iter()
            .map(|(path, r)| match r {
                Ok((k, d)) => serde_json::json!({"path": path, "kind": k, "description": d}),
                Err(e) => serde_json::json!({"path": path, "error": e}),
            })
            .collect();
        let list: Vec<_> = rows
            .iter()
            .map(|(n, k, d)| serde_json::json!({"name": n, "kind": k, "description": d}))
            .collect();
        println!(
            "{}",
            serde_json::json!({ "presets": list, "files": files, "default_chain": presets::DEFAULT_CHAIN, "default_gas": presets::DEFAULT_GAS })
        );
        return Ok(());
    }
    for kind in ["chain", "gas"] {
        println!("{kind}:");
        for (n, _, d) in rows.iter().filter(|r| r.1 == kind) {
            println!("  {n:<22} {d}");
        }
        for (path, r) in &files {
            if let Ok((k, d)) = r
                && *k == kind
            {
                println!("  {path:<22} {d}");
            }
        }
    }
    let bad: Vec<_> = files
        .iter()
        .filter_map(|(p, r)| r.as_ref().err().map(|e| (p, e)))
        .collect();
    if !bad.is_empty() {
        println!("not valid (the picker shows them too, with the error):");
        for (p, e) in bad {
            println!("  {p:<22} {e}");
        }
    }
    println!(
        "\n`grainline run NAME` runs a preset; `chain` and `gas` name the defaults ({}, {}).",
        presets::DEFAULT_CHAIN,
        presets::DEFAULT_GAS
    );
    Ok(())
}

/// Scene files in `dir` the picker lists too (a copy of a preset, unchanged, is left out):
/// path, and kind and description, or why it does not load.
type SceneFile = (String, Result<(&'static str, String), String>);

fn scene_files(dir: &std::path::Path) -> Vec<SceneFile> {
    let mut picker = crate::tui::picker::Picker {
        entries: Vec::new(),
        selected: 0,
    };
    picker.add_dir(dir);
    picker
        .entries
        .iter()
        .map(|e| {
            let r = match &e.loaded {
                Ok(l) => Ok((l.scene.kind(), l.scene.description.clone())),
                Err(err) => Err(err.clone()),
            };
            (e.name.clone(), r)
        })
        .collect()
}

fn keys(json: bool) -> CliResult {
    if json {
        let list: Vec<_> = schema::KEYS
            .iter()
            .map(|k| {
                serde_json::json!({"key": k.key, "scope": format!("{:?}", k.scope).to_lowercase(),
                "accepted": k.ty.accepted(), "default": k.default, "help": k.help})
            })
            .collect();
        println!("{}", serde_json::json!({ "keys": list }));
        return Ok(());
    }
    for k in schema::KEYS {
        let scope = match k.scope {
            schema::Scope::Both => "both",
            schema::Scope::Chain => "chain",
            schema::Scope::Gas => "gas",
        };
        println!(
            "{:<30} {:<6} {}\n{:<37} accepts {}; default {}",
            k.key,
            scope,
            k.help,
            "",
            k.ty.accepted(),
            k.default
        );
    }
    Ok(())
}
