//! Scenes: a TOML file (or a built-in preset) plus `--set` overrides → a validated `Scene`.
//! Every effect is opt-in; errors name the file position or flag, the key and what is accepted.

pub mod budget;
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
        let text = read_scene_file(path, spec)?;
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

/// Largest scene file read. Scenes are a few hundred bytes; a file near this is not one.
pub const MAX_SCENE_BYTES: u64 = 1 << 20;

/// Read a scene file without waiting on or filling memory from something that is not one:
/// the type is checked before opening (a FIFO would block the open), the open does not block
/// anyway (the path may change in between), the open file is checked again (fstat), and at
/// most the limit + 1 bytes are read.
fn read_scene_file(path: &std::path::Path, spec: &str) -> Result<String, LoadError> {
    use std::io::Read;
    use std::os::unix::fs::OpenOptionsExt;
    let io = |e: std::io::Error| LoadError::Io(spec.to_string(), e.to_string());
    let regular = |meta: &std::fs::Metadata| -> Result<(), LoadError> {
        if !meta.is_file() {
            return Err(LoadError::NotAFile(spec.to_string(), file_kind(meta)));
        }
        if meta.len() > MAX_SCENE_BYTES {
            return Err(LoadError::TooLarge(spec.to_string(), meta.len()));
        }
        Ok(())
    };
    regular(&std::fs::metadata(path).map_err(io)?)?;
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
        .map_err(io)?;
    regular(&file.metadata().map_err(io)?)?;
    let mut buf = Vec::new();
    file.take(MAX_SCENE_BYTES + 1)
        .read_to_end(&mut buf)
        .map_err(io)?;
    if buf.len() as u64 > MAX_SCENE_BYTES {
        return Err(LoadError::TooLarge(spec.to_string(), buf.len() as u64));
    }
    String::from_utf8(buf).map_err(|e| {
        LoadError::Io(
            spec.to_string(),
            format!(
                "not utf-8 text (byte {}): a scene is a toml file",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

fn file_kind(meta: &std::fs::Metadata) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    let t = meta.file_type();
    if t.is_dir() {
        "a directory"
    } else if t.is_fifo() {
        "a fifo (named pipe)"
    } else if t.is_char_device() || t.is_block_device() {
        "a device"
    } else if t.is_socket() {
        "a socket"
    } else {
        "not a regular file"
    }
}

#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("{0} is {1}, not a scene file: expected a toml file")]
    NotAFile(String, &'static str),
    #[error(
        "{0} is {1} bytes, larger than a scene file can be ({MAX_SCENE_BYTES} bytes = 1 MiB): expected a toml scene"
    )]
    TooLarge(String, u64),
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error("cannot read scene file {0}: {1}")]
    Io(String, String),
    #[error("no scene file or built-in preset named `{0}`; `grainline scenes` lists the presets")]
    NotFound(String),
}
