//! The scene picker: built-in presets (every `sessions/*.toml` at build time), scene files
//! in the working directory's `sessions/` that differ from them, and opened files, grouped
//! chain / gas, with a preview of the selected scene's parameters.

use super::theme::Theme;
use crate::scene::{self, Loaded, presets, value::Val};
use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Widget, Wrap};

pub struct Entry {
    pub name: String,
    /// "chain", "gas", or "?" for a scene that does not validate.
    pub kind: &'static str,
    pub description: String,
    pub loaded: Result<Loaded, String>,
}

pub struct Picker {
    pub entries: Vec<Entry>,
    pub selected: usize,
}

impl Picker {
    pub fn from_presets() -> Self {
        let mut p = Picker {
            entries: Vec::new(),
            selected: 0,
        };
        for pr in presets::all() {
            let loaded =
                scene::from_text(pr.text, &format!("<built-in {}>", pr.name), pr.name, &[]);
            p.push(pr.name.to_string(), loaded.map_err(|e| e.to_string()));
        }
        let default = p
            .entries
            .iter()
            .position(|e| e.name == presets::DEFAULT_CHAIN);
        p.selected = default.or(p.order().first().copied()).unwrap_or(0);
        p
    }

    /// Scene files in `dir` (the working directory's `sessions/`) that are not a built-in
    /// preset as compiled in: new or edited scenes show beside the presets. Returns how many.
    pub fn add_dir(&mut self, dir: &std::path::Path) -> usize {
        let Ok(read) = std::fs::read_dir(dir) else {
            return 0;
        };
        let mut paths: Vec<_> = read
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        paths.sort();
        let mut added = 0;
        for path in paths {
            let text = std::fs::read_to_string(&path).unwrap_or_default();
            let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
            if presets::find(stem).is_some_and(|p| p.name == stem && p.text == text) {
                continue;
            }
            let shown = path.display().to_string();
            let loaded = scene::load(&shown, &[]).map_err(|e| e.to_string());
            self.push(shown, loaded);
            added += 1;
        }
        added
    }

    fn push(&mut self, name: String, loaded: Result<Loaded, String>) -> usize {
        let (kind, description) = match &loaded {
            Ok(l) => (l.scene.kind(), l.scene.description.clone()),
            Err(e) => ("?", e.clone()),
        };
        self.entries.push(Entry {
            name,
            kind,
            description,
            loaded,
        });
        self.entries.len() - 1
    }

    /// Open a scene file (or preset name) and select it; the error is the CLI's message.
    pub fn open(&mut self, path: &str) -> Result<(), String> {
        let loaded = scene::load(path, &[]).map_err(|e| e.to_string())?;
        self.selected = self.push(path.to_string(), Ok(loaded));
        Ok(())
    }

    /// Entry indices in display order: chain, then gas, then invalid ones.
    pub fn order(&self) -> Vec<usize> {
        let mut o = Vec::new();
        for kind in ["chain", "gas", "?"] {
            o.extend((0..self.entries.len()).filter(|&i| self.entries[i].kind == kind));
        }
        o
    }

    pub fn move_by(&mut self, delta: isize) {
        let o = self.order();
        let Some(pos) = o.iter().position(|&i| i == self.selected) else {
            return;
        };
        let new = (pos as isize + delta).clamp(0, o.len() as isize - 1) as usize;
        self.selected = o[new];
    }

    /// Jump to the first entry of the other group.
    pub fn switch_group(&mut self) {
        let kind = self.current().map_or("chain", |e| e.kind);
        let want = if kind == "chain" { "gas" } else { "chain" };
        if let Some(i) = self
            .order()
            .into_iter()
            .find(|&i| self.entries[i].kind == want)
        {
            self.selected = i;
        }
    }

    pub fn current(&self) -> Option<&Entry> {
        self.entries.get(self.selected)
    }
}

/// Scalar keys of a scene as `key = value` lines (the scene file as written, not defaults).
pub fn preview_lines(l: &Loaded) -> Vec<(String, String)> {
    l.flat
        .entries
        .iter()
        .filter(|(k, e)| {
            !matches!(k.as_str(), "kind" | "name" | "description") && e.val != Val::Table
        })
        .map(|(k, e)| (k.clone(), e.val.to_string()))
        .collect()
}

pub struct PickerView<'a> {
    pub picker: &'a Picker,
    pub theme: Theme,
}

impl Widget for PickerView<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let t = self.theme;
        let list_w = if area.width >= 60 { 26 } else { area.width / 2 };
        let [left, right] =
            Layout::horizontal([Constraint::Length(list_w), Constraint::Min(0)]).areas(area);
        let block = Block::bordered().title(Span::styled(" scenes ", t.title()));
        let inner = block.inner(left);
        block.render(left, buf);
        let mut rows: Vec<(Line, bool)> = Vec::new();
        let mut last_kind = "";
        for i in self.picker.order() {
            let e = &self.picker.entries[i];
            if e.kind != last_kind {
                last_kind = e.kind;
                let head = match e.kind {
                    "chain" => "chain (O-ring pulse)",
                    "gas" => "gas (thermal walls)",
                    _ => "invalid",
                };
                rows.push((Line::styled(head, t.title()), false));
            }
            let sel = i == self.picker.selected;
            let style = if sel {
                t.selected()
            } else {
                ratatui::style::Style::new()
            };
            let mark = if sel { "▸ " } else { "  " };
            rows.push((Line::styled(format!("{mark}{}", e.name), style), sel));
        }
        let h = inner.height as usize;
        let sel_row = rows.iter().position(|r| r.1).unwrap_or(0);
        let skip = if sel_row >= h { sel_row + 1 - h } else { 0 };
        let lines: Vec<Line> = rows.into_iter().skip(skip).take(h).map(|r| r.0).collect();
        Paragraph::new(lines).render(inner, buf);

        let block = Block::bordered().title(Span::styled(" preview ", t.title()));
        let inner = block.inner(right);
        block.render(right, buf);
        let Some(e) = self.picker.current() else {
            return;
        };
        let mut lines = vec![Line::styled(format!("{} · {}", e.name, e.kind), t.title())];
        match &e.loaded {
            Ok(l) => {
                if !e.description.is_empty() {
                    lines.push(Line::raw(e.description.clone()));
                }
                lines.push(Line::raw(""));
                let kw = preview_lines(l)
                    .iter()
                    .map(|(k, _)| k.chars().count())
                    .max()
                    .unwrap_or(0);
                for (k, v) in preview_lines(l) {
                    lines.push(Line::from(vec![
                        Span::styled(format!("{k:<kw$} "), t.dim()),
                        Span::raw(v),
                    ]));
                }
                for w in &l.warnings {
                    lines.push(Line::styled(format!("warning: {w}"), t.warn()));
                }
            }
            Err(msg) => lines.push(Line::styled(msg.clone(), t.bad())),
        }
        Paragraph::new(lines)
            .wrap(Wrap { trim: false })
            .render(inner, buf);
    }
}
