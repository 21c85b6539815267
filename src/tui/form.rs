//! The parameter form: every scene key that applies to the scene's kind, editable before a
//! run starts, validated by `scene::rebuild` so its messages are exactly the CLI's.

use super::theme::Theme;
use crate::scene::schema::{self, KeyDef, Scope, Ty};
use crate::scene::{self, Loaded, value::Val};
use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Widget, Wrap};
use std::collections::BTreeMap;

pub struct Form {
    pub name: String,
    base: Loaded,
    /// The scene with the edits so far (always valid).
    pub current: Loaded,
    /// Accepted edits, as `--set` assignments (applied to the base in order).
    pub sets: Vec<String>,
    pub keys: Vec<&'static KeyDef>,
    pub selected: usize,
    /// The text being typed into the selected row.
    pub editing: Option<String>,
    pub error: Option<String>,
    /// The values an effect table had when it was switched off, as assignments: switching
    /// it on again (or setting one of its keys) brings them back.
    stash: BTreeMap<String, Vec<String>>,
    /// Esc was pressed with edits not yet used by a run: asking whether to drop them.
    pub confirm_discard: bool,
}

impl Form {
    pub fn new(loaded: Loaded) -> Self {
        let scope = if loaded.scene.chain().is_some() {
            Scope::Chain
        } else {
            Scope::Gas
        };
        let keys = schema::KEYS
            .iter()
            .filter(|k| k.scope == Scope::Both || k.scope == scope)
            .collect();
        Form {
            name: loaded.scene.name.clone(),
            base: loaded.clone(),
            current: loaded,
            sets: Vec::new(),
            keys,
            selected: 0,
            editing: None,
            error: None,
            stash: BTreeMap::new(),
            confirm_discard: false,
        }
    }

    /// The value a key has in the edited scene, as it would be typed ("" = default).
    pub fn value_of(&self, def: &KeyDef) -> String {
        let flat = &self.current.flat;
        if def.ty == Ty::Effect {
            return if flat.has_table(def.key) {
                "on".into()
            } else {
                "off".into()
            };
        }
        match flat.get(def.key) {
            Some(e) => match &e.val {
                scene::value::Val::Str(s) => s.clone(),
                v => v.to_string(),
            },
            None => String::new(),
        }
    }

    pub fn move_by(&mut self, delta: isize) {
        self.selected =
            (self.selected as isize + delta).clamp(0, self.keys.len() as isize - 1) as usize;
    }

    /// Enter on a row: effects toggle (keeping their values for switching back on), other
    /// keys open for typing.
    pub fn begin_edit(&mut self) {
        let def = self.keys[self.selected];
        if def.ty != Ty::Effect {
            self.editing = Some(self.value_of(def));
            return;
        }
        let key = def.key;
        if self.value_of(def) == "on" {
            let kept = self.table_assignments(key);
            if self.apply(vec![format!("{key}=off")]) {
                self.stash.insert(key.to_string(), kept);
            }
        } else {
            let mut sets = vec![format!("{key}=on")];
            sets.extend(self.stash.get(key).cloned().unwrap_or_default());
            if self.apply(sets) {
                self.stash.remove(key);
            }
        }
    }

    /// The keys set below table `key` in the edited scene, as `--set` assignments.
    fn table_assignments(&self, key: &str) -> Vec<String> {
        let prefix = format!("{key}.");
        self.current
            .flat
            .entries
            .iter()
            .filter(|(k, _)| k.starts_with(&prefix))
            .filter_map(|(k, e)| match &e.val {
                Val::Table => None,
                v => Some(format!("{k}={v}")),
            })
            .collect()
    }

    /// Enter while typing: validate the whole scene with this edit; keep it only if valid.
    pub fn commit(&mut self) {
        let Some(text) = self.editing.take() else {
            return;
        };
        let key = self.keys[self.selected].key;
        if !self.apply_key(key, format!("{key}={}", text.trim())) {
            // Keep what was typed so it can be fixed.
            self.editing = Some(text);
        }
    }

    /// A typed `key=value` (the `:` prompt): selects that key's row and applies it.
    pub fn assign(&mut self, assignment: &str) -> bool {
        let key = assignment.split('=').next().unwrap_or("").trim();
        if let Some(i) = self.keys.iter().position(|k| k.key == key) {
            self.selected = i;
        }
        self.apply_key(key, assignment.trim().to_string())
    }

    /// One key's assignment; a key of a switched-off table brings the table's other values
    /// back with it (`effects.walls.t_left=3` needs the t_right it had).
    fn apply_key(&mut self, key: &str, assignment: String) -> bool {
        let table = self
            .stash
            .keys()
            .find(|t| key.starts_with(&format!("{t}.")))
            .cloned();
        let Some(table) = table.filter(|t| !self.current.flat.has_table(t)) else {
            return self.apply(vec![assignment]);
        };
        let mut sets: Vec<String> = self.stash[&table]
            .iter()
            .filter(|a| a.split('=').next() != Some(key))
            .cloned()
            .collect();
        sets.push(assignment);
        let ok = self.apply(sets);
        if ok {
            self.stash.remove(&table);
        }
        ok
    }

    /// Has the form edits that Esc would drop?
    pub fn dirty(&self) -> bool {
        !self.sets.is_empty()
    }

    /// Apply these assignments together (all or none).
    fn apply(&mut self, assignments: Vec<String>) -> bool {
        let mut sets = self.sets.clone();
        sets.extend(assignments);
        match scene::rebuild(&self.base.flat, &self.name, &sets) {
            Ok(l) => {
                self.sets = sets;
                self.current = l;
                self.error = None;
                true
            }
            Err(e) => {
                self.error = Some(e.to_string());
                false
            }
        }
    }
}

pub struct FormView<'a> {
    pub form: &'a Form,
    pub theme: Theme,
}

impl Widget for FormView<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let (f, t) = (self.form, self.theme);
        let def = f.keys[f.selected];
        let mut info_lines = vec![
            Line::raw(def.help.to_string()),
            Line::styled(
                format!("accepts {}; default {}", def.ty.accepted(), def.default),
                t.dim(),
            ),
        ];
        if f.confirm_discard {
            info_lines.push(Line::styled(
                format!(
                    "drop {} unsaved edit(s) and go back? y drops them, n (or Esc) stays",
                    f.sets.len()
                ),
                t.warn(),
            ));
        } else if let Some(e) = &f.error {
            info_lines.push(Line::styled(e.clone(), t.bad()));
        } else {
            info_lines.push(Line::styled("scene is valid — r starts the run", t.good()));
        }
        // The box grows to show every message in full (the list keeps at least 3 rows).
        let inner_w = area.width.saturating_sub(2).max(1) as usize;
        let needed: usize = info_lines
            .iter()
            .map(|l| wrapped_rows(&l.to_string(), inner_w))
            .sum();
        let info_h = (needed as u16 + 2).clamp(5, area.height.saturating_sub(3).max(5));
        let [list, info] =
            Layout::vertical([Constraint::Min(3), Constraint::Length(info_h)]).areas(area);
        let title = format!(" parameters · {} · {} edit(s) ", f.name, f.sets.len());
        let block = Block::bordered().title(Span::styled(title, t.title()));
        let inner = block.inner(list);
        block.render(list, buf);
        let h = inner.height as usize;
        let skip = if f.selected >= h {
            f.selected + 1 - h
        } else {
            0
        };
        let kw = f
            .keys
            .iter()
            .map(|k| k.key.len())
            .max()
            .unwrap_or(0)
            .min(inner.width as usize / 2);
        let lines: Vec<Line> = f
            .keys
            .iter()
            .enumerate()
            .skip(skip)
            .take(h)
            .map(|(i, def)| {
                let sel = i == f.selected;
                let (val, vstyle) = match (&f.editing, sel) {
                    (Some(buf), true) => (format!("{buf}▏"), t.selected()),
                    _ => {
                        let v = f.value_of(def);
                        let d = def.default;
                        let d = if d.starts_with('(') {
                            d.to_string()
                        } else {
                            format!("({d})")
                        };
                        if v.is_empty() {
                            (d, t.dim())
                        } else {
                            (v, ratatui::style::Style::new())
                        }
                    }
                };
                let kstyle = if sel {
                    t.selected()
                } else {
                    ratatui::style::Style::new()
                };
                Line::from(vec![
                    Span::styled(format!("{:<kw$}", def.key), kstyle),
                    Span::raw(" "),
                    Span::styled(val, vstyle),
                ])
            })
            .collect();
        Paragraph::new(lines).render(inner, buf);

        Paragraph::new(info_lines)
            .wrap(Wrap { trim: true })
            .block(Block::bordered())
            .render(info, buf);
    }
}

/// Rows a word-wrapped line takes at this width (greedy, as the paragraph wraps; a word
/// longer than the width is broken).
pub fn wrapped_rows(text: &str, width: usize) -> usize {
    let width = width.max(1);
    let (mut rows, mut col) = (1, 0usize);
    for word in text.split_whitespace() {
        let w = Span::raw(word).width().max(1);
        if col > 0 && col + 1 + w <= width {
            col += 1 + w;
        } else if col == 0 && w <= width {
            col = w;
        } else {
            if col > 0 {
                rows += 1;
            }
            rows += (w - 1) / width;
            col = (w - 1) % width + 1;
        }
    }
    rows
}
