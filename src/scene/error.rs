//! Scene errors that say where (file:line:column or the `--set` flag), which key, what was
//! given and what would be accepted.

use std::fmt;

/// Where a scene value came from.
#[derive(Clone, Debug, PartialEq)]
pub enum Origin {
    /// A position in a scene file (1-based line and column).
    File {
        path: String,
        line: usize,
        col: usize,
    },
    /// A `--set key=value` flag (or the TUI's parameter form).
    Flag(String),
    /// The scene as a whole (a missing key, a combination of keys).
    Scene(String),
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Origin::File { path, line, col } => write!(f, "{path}:{line}:{col}"),
            Origin::Flag(s) => write!(f, "--set {s}"),
            Origin::Scene(path) => write!(f, "{path}"),
        }
    }
}

/// A scene that cannot run, with everything needed to fix it.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{origin}: {message}")]
pub struct SceneError {
    pub origin: Origin,
    /// The dotted key concerned (empty for a syntax error).
    pub key: String,
    pub message: String,
}

impl SceneError {
    pub fn new(origin: Origin, key: impl Into<String>, message: impl Into<String>) -> Self {
        SceneError {
            origin,
            key: key.into(),
            message: message.into(),
        }
    }
}

/// Byte offset → 1-based (line, column).
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rfind('\n').map_or(offset, |p| offset - p - 1) + 1;
    (line, col)
}
