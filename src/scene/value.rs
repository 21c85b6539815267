//! Scene values as a flat map of dotted keys, each remembering where it came from, so that
//! files, `--set` flags and the TUI form all go through one validation.

use super::error::{Origin, SceneError, line_col};
use super::schema::{self, Scope, Ty};
use std::collections::BTreeMap;
use std::fmt;

/// A scene value before it is checked against the schema.
#[derive(Clone, Debug, PartialEq)]
pub enum Val {
    Float(f64),
    Int(i64),
    Str(String),
    Bool(bool),
    List(Vec<Val>),
    /// A table header (`[effects.gravity]`): its presence switches an effect on.
    Table,
}

impl fmt::Display for Val {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Val::Float(x) => write!(f, "{x}"),
            Val::Int(i) => write!(f, "{i}"),
            Val::Str(s) => write!(f, "\"{s}\""),
            Val::Bool(b) => write!(f, "{b}"),
            Val::List(v) => {
                write!(f, "[")?;
                for (i, x) in v.iter().enumerate() {
                    if i > 0 {
                        write!(f, ", ")?;
                    }
                    write!(f, "{x}")?;
                }
                write!(f, "]")
            }
            Val::Table => write!(f, "(table)"),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    pub val: Val,
    pub origin: Origin,
}

/// Every key of a scene, dotted, with its origin.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Flat {
    pub entries: BTreeMap<String, Entry>,
    /// Name used for scene-level messages (the file path, or "scene").
    pub source: String,
}

impl Flat {
    /// Parse TOML text; `path` names the file in messages.
    pub fn parse(text: &str, path: &str) -> Result<Flat, SceneError> {
        let doc = toml_edit::Document::parse(text.to_string()).map_err(|e| {
            let (line, col) = line_col(text, e.span().map_or(0, |s| s.start));
            let msg = e.message().trim().to_lowercase().replace('\n', "; ");
            SceneError::new(
                Origin::File {
                    path: path.into(),
                    line,
                    col,
                },
                "",
                format!("not valid toml: {msg}"),
            )
        })?;
        let mut flat = Flat {
            entries: BTreeMap::new(),
            source: path.to_string(),
        };
        let at = |span: Option<std::ops::Range<usize>>| {
            let (line, col) = line_col(text, span.map_or(0, |s| s.start));
            Origin::File {
                path: path.to_string(),
                line,
                col,
            }
        };
        walk_table(doc.as_table(), "", &mut flat, &at)?;
        Ok(flat)
    }

    /// Apply one `key=value` override (value parsed as TOML, else taken as a bare string;
    /// `off` removes an effect table, `on` adds an empty one).
    pub fn set(&mut self, assignment: &str) -> Result<(), SceneError> {
        let origin = Origin::Flag(assignment.to_string());
        let Some((key, raw)) = assignment.split_once('=') else {
            return Err(SceneError::new(
                origin,
                "",
                "expected key=value, e.g. --set chain.grains=2000",
            ));
        };
        let key = key.trim().to_string();
        let raw = raw.trim();
        if key.is_empty() || key.split('.').any(|p| p.is_empty()) {
            return Err(SceneError::new(
                origin,
                key,
                "the key must be a dotted name like chain.b",
            ));
        }
        if matches!(raw, "off" | "none" | "on") {
            check_switchable(&key, &origin)?;
        }
        let is_effect = super::schema::find(&key).is_some_and(|d| d.ty == Ty::Effect);
        match raw {
            "off" | "none" => {
                let prefix = format!("{key}.");
                self.entries
                    .retain(|k, _| k != &key && !k.starts_with(&prefix));
                return Ok(());
            }
            // `on` makes an effect table; for anything else it is a value (a bool reads it).
            "on" if is_effect => {
                self.entries.insert(
                    key,
                    Entry {
                        val: Val::Table,
                        origin,
                    },
                );
                return Ok(());
            }
            _ => {}
        }
        let val = parse_scalar(raw);
        let prefix = format!("{key}.");
        // Replacing a whole table by a scalar would leave orphaned keys: drop them.
        self.entries.retain(|k, _| !k.starts_with(&prefix));
        self.entries.insert(key, Entry { val, origin });
        Ok(())
    }

    pub fn get(&self, key: &str) -> Option<&Entry> {
        self.entries.get(key)
    }

    /// Is a table present, either as a header or through any key below it?
    pub fn has_table(&self, key: &str) -> bool {
        let prefix = format!("{key}.");
        self.entries.contains_key(key) || self.entries.keys().any(|k| k.starts_with(&prefix))
    }

    pub fn origin_of(&self, key: &str) -> Origin {
        let prefix = format!("{key}.");
        self.entries
            .iter()
            .find(|(k, _)| *k == key || k.starts_with(&prefix))
            .map(|(_, e)| e.origin.clone())
            .unwrap_or_else(|| Origin::Scene(self.source.clone()))
    }
}

/// `off`/`none`/`on` apply to a known key; a group such as `effects` is not an effect, and an
/// unknown key would otherwise be switched off silently.
fn check_switchable(key: &str, origin: &Origin) -> Result<(), SceneError> {
    if schema::GROUPS.contains(&key) {
        let effects: Vec<&str> = schema::KEYS
            .iter()
            .filter(|k| k.ty == Ty::Effect)
            .map(|k| k.key)
            .collect();
        return Err(SceneError::new(
            origin.clone(),
            key,
            format!(
                "`{key}` is a group of keys, not something to switch on or off: switch one effect, e.g. --set effects.gravity=off; the effect tables are {}",
                effects.join(", ")
            ),
        ));
    }
    if schema::find(key).is_none() {
        let hint = schema::suggest(key, Scope::Chain)
            .or_else(|| schema::suggest(key, Scope::Gas))
            .map(|s| format!("; did you mean `{s}`?"))
            .unwrap_or_else(|| "; `grainline scenes --keys` lists every key".into());
        return Err(SceneError::new(
            origin.clone(),
            key,
            format!("unknown key `{key}`{hint}"),
        ));
    }
    Ok(())
}

fn parse_scalar(raw: &str) -> Val {
    match raw.parse::<toml_edit::Value>() {
        Ok(v) => from_value(&v).unwrap_or_else(|| Val::Str(raw.to_string())),
        Err(_) => Val::Str(raw.trim_matches('"').to_string()),
    }
}

fn from_value(v: &toml_edit::Value) -> Option<Val> {
    Some(match v {
        toml_edit::Value::Float(f) => Val::Float(*f.value()),
        toml_edit::Value::Integer(i) => Val::Int(*i.value()),
        toml_edit::Value::String(s) => Val::Str(s.value().clone()),
        toml_edit::Value::Boolean(b) => Val::Bool(*b.value()),
        toml_edit::Value::Array(a) => {
            Val::List(a.iter().map(from_value).collect::<Option<Vec<_>>>()?)
        }
        _ => return None,
    })
}

fn walk_table(
    table: &toml_edit::Table,
    prefix: &str,
    flat: &mut Flat,
    at: &dyn Fn(Option<std::ops::Range<usize>>) -> Origin,
) -> Result<(), SceneError> {
    for (k, item) in table.iter() {
        let key = if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        };
        let key_span = table.key(k).and_then(|kk| kk.span());
        match item {
            toml_edit::Item::Table(t) => {
                flat.entries.insert(
                    key.clone(),
                    Entry {
                        val: Val::Table,
                        origin: at(t.span().or(key_span)),
                    },
                );
                walk_table(t, &key, flat, at)?;
            }
            toml_edit::Item::Value(toml_edit::Value::InlineTable(t)) => {
                flat.entries.insert(
                    key.clone(),
                    Entry {
                        val: Val::Table,
                        origin: at(key_span),
                    },
                );
                let t = t.clone().into_table();
                walk_table(&t, &key, flat, at)?;
            }
            toml_edit::Item::Value(v) => {
                let origin = at(v.span().or(key_span));
                let Some(val) = from_value(v) else {
                    return Err(SceneError::new(
                        origin,
                        key,
                        "dates and nested arrays are not scene values",
                    ));
                };
                flat.entries.insert(key, Entry { val, origin });
            }
            toml_edit::Item::ArrayOfTables(a) => {
                return Err(SceneError::new(
                    at(a.span().or(key_span)),
                    key,
                    "arrays of tables are not scene values",
                ));
            }
            toml_edit::Item::None => {}
        }
    }
    Ok(())
}
