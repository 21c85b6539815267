//! Scenes: a TOML file (or a built-in preset) plus `--set` overrides → a validated `Scene`.
//! Every effect is opt-in; errors name the file position or flag, the key and what is accepted.

pub mod build;
pub mod emit;
pub mod error;
pub mod presets;
pub mod schema;
pub mod types;
pub mod value;

pub use error::{Origin, SceneError};
pub use types::*;
use value::Flat;

/// A loaded scene with its warnings and the flat keys it came from (so it can be re-edited).
#[derive(Clone, Debug)]
pub struct Loaded {
    pub scene: Scene,
    pub warnings: Vec<String>,
    pub flat: Flat,
}

/// Parse scene text, apply overrides, validate.
pub fn from_text(
    text: &str,
    path: &str,
    default_name: &str,
    sets: &[String],
) -> Result<Loaded, SceneError> {
    let mut flat = Flat::parse(text, path)?;
    for s in sets {
        flat.set(s)?;
    }
    let (scene, warnings) = build::build(&flat, default_name)?;
    Ok(Loaded {
        scene,
        warnings,
        flat,
    })
}

/// Re-validate already-parsed keys after more overrides (the TUI form).
pub fn rebuild(flat: &Flat, default_name: &str, sets: &[String]) -> Result<Loaded, SceneError> {
    let mut flat = flat.clone();
    for s in sets {
        flat.set(s)?;
    }
    let (scene, warnings) = build::build(&flat, default_name)?;
    Ok(Loaded {
        scene,
        warnings,
        flat,
    })
}

/// Load from a path, or from a built-in preset name when no such file exists.
pub fn load(spec: &str, sets: &[String]) -> Result<Loaded, LoadError> {
    let path = std::path::Path::new(spec);
    if path.exists() {
        let text = std::fs::read_to_string(path)
            .map_err(|e| LoadError::Io(spec.to_string(), e.to_string()))?;
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("scene");
        return Ok(from_text(&text, spec, stem, sets)?);
    }
    match presets::find(spec) {
        Some(p) => Ok(from_text(
            p.text,
            &format!("<built-in {}>", p.name),
            p.name,
            sets,
        )?),
        None => Err(LoadError::NotFound(spec.to_string())),
    }
}

#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error("cannot read scene file {0}: {1}")]
    Io(String, String),
    #[error("no scene file or built-in preset named `{0}`; `grainline scenes` lists the presets")]
    NotFound(String),
}
