//! The parameter form: every scene key that applies to the scene's kind, editable before a
//! run starts, validated by `scene::rebuild` so its messages are exactly the CLI's.

use super::theme::Theme;
use crate::scene::schema::{self, KeyDef, Scope, Ty};
use crate::scene::{self, Loaded};
use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Widget, Wrap};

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

    /// Enter on a row: effects toggle, other keys open for typing.
    pub fn begin_edit(&mut self) {
        let def = self.keys[self.selected];
        if def.ty == Ty::Effect {
            let v = if self.value_of(def) == "on" {
                "off"
            } else {
                "on"
            };
            let _ = self.apply(format!("{}={v}", def.key));
        } else {
            self.editing = Some(self.value_of(def));
        }
    }

    /// Enter while typing: validate the whole scene with this edit; keep it only if valid.
    pub fn commit(&mut self) {
        let Some(text) = self.editing.take() else {
            return;
        };
        let key = self.keys[self.selected].key;
        if !self.apply(format!("{key}={}", text.trim())) {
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
        self.apply(assignment.trim().to_string())
    }

    fn apply(&mut self, assignment: String) -> bool {
        let mut sets = self.sets.clone();
        sets.push(assignment);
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
        let [list, info] =
            Layout::vertical([Constraint::Min(3), Constraint::Length(5)]).areas(area);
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

        let def = f.keys[f.selected];
        let mut lines = vec![
            Line::raw(def.help.to_string()),
            Line::styled(
                format!("accepts {}; default {}", def.ty.accepted(), def.default),
                t.dim(),
            ),
        ];
        if let Some(e) = &f.error {
            lines.push(Line::styled(e.clone(), t.bad()));
        } else {
            lines.push(Line::styled("scene is valid — r starts the run", t.good()));
        }
        Paragraph::new(lines)
            .wrap(Wrap { trim: true })
            .block(Block::bordered())
            .render(info, buf);
    }
}
