//! Every key, per screen: the `?` overlay and the one-line hints at the bottom come from
//! these tables, so what is shown is what is bound.

use super::theme::Theme;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, Paragraph, Widget, Wrap};

pub type Keys = &'static [(&'static str, &'static str)];

pub const GLOBAL: Keys = &[
    ("?", "show / hide this help"),
    ("q", "quit (a running recording is finished first)"),
    ("Ctrl-C", "quit"),
];

pub const PICKER: Keys = &[
    ("↑↓ / k j", "select a scene"),
    ("Tab ←→ / h l", "jump between the chain and gas groups"),
    (
        "Enter",
        "run the selected scene (each run records a new file)",
    ),
    ("e", "edit its parameters before running"),
    (
        "o",
        "open a scene file or a .mcap recording (Tab completes, lists)",
    ),
    ("Esc", "quit"),
];

pub const FORM: Keys = &[
    ("↑↓ / k j", "select a key (PgUp/PgDn: by page)"),
    (
        "Enter",
        "edit the value / accept it (effects toggle on/off)",
    ),
    ("Esc", "cancel typing, or go back"),
    (
        ":",
        "type key=value for any key, as with --set (pace= sets the run's pace)",
    ),
    ("r", "start the run with these parameters"),
];

pub const LIVE: Keys = &[
    ("Space / p", "pause / resume"),
    ("s → l / S", "one step / 100 steps (pauses)"),
    ("+ ↑ k / - ↓ j", "faster / slower: the pace or cap ×2 / ÷2"),
    ("m", "as fast as possible / back to the pace"),
    ("[ ]", "gas: left wall temperature ÷1.1 / ×1.1"),
    ("{ }", "gas: right wall temperature ÷1.1 / ×1.1"),
    ("g / G", "gas: damping γ ÷2 / ×2"),
    (
        ":",
        "a change: pace=4 (or max), rate=1000, t_left=4, gamma=1e-3",
    ),
    ("R", "recording on / off (the footer names the file)"),
    ("r", "restart (with the changes so far): a new recording"),
    ("e", "edit parameters, then r restarts"),
    ("Esc", "stop and go back to the picker"),
];

pub const REPLAY: Keys = &[
    ("Space / p", "play / pause"),
    ("→ ← / l h", "one frame forward / back"),
    ("] [", "100 frames forward / back"),
    ("Home End / g G", "first / last frame"),
    ("+ / -", "faster / slower playback"),
    (":", "jump: a step number, or t=TIME"),
    ("Esc", "back"),
];

/// The bottom line's short forms, most used first (the line is cut at the right edge).
pub const PICKER_HINTS: Keys = &[
    ("↑↓", "select"),
    ("Enter", "run"),
    ("e", "edit"),
    ("o", "open"),
    ("q", "quit"),
];
pub const FORM_HINTS: Keys = &[
    ("↑↓", "select"),
    ("Enter", "edit"),
    ("r", "run"),
    ("Esc", "back"),
];
pub const CHAIN_HINTS: Keys = &[
    ("Space", "pause"),
    ("s", "step"),
    ("+-", "speed"),
    ("m", "max"),
    ("R", "rec"),
    ("e", "edit"),
    ("r", "restart"),
    ("Esc", "back"),
];
/// At 80 columns the line keeps edit, restart and back (step, `:` and R are in the help;
/// R is also named on the recording line above).
pub const GAS_HINTS: Keys = &[
    ("Space", "pause"),
    ("+-", "speed"),
    ("[]{}", "walls"),
    ("gG", "γ"),
    ("e", "edit"),
    ("r", "restart"),
    ("Esc", "back"),
    (":", "set"),
    ("s", "step"),
];
pub const REPLAY_HINTS: Keys = &[
    ("Space", "play"),
    ("←→", "frame"),
    ("[]", "±100"),
    ("+-", "speed"),
    (":", "jump"),
    ("Esc", "back"),
];

/// Keys the bottom line gives up first when it is narrower than all the hints (each is in
/// the `?` help; R is also named on the recording line): what is left — pause, edit,
/// restart, back, frame — is what a person needs to steer and to leave.
const DROPPED_FIRST: &[&str] = &[":", "s", "m", "R", "gG", "[]", "[]{}", "+-", "o"];

/// The bottom line: `?` first, then the keys that fit in `width`, dropping the dispensable
/// ones (in `DROPPED_FIRST` order) rather than cutting the line at the right edge.
pub fn hints(keys: Keys, theme: Theme, width: u16) -> Line<'static> {
    let len = |ks: &[(&str, &str)]| -> usize {
        "? help  ".len()
            + ks.iter()
                .map(|(k, w)| k.chars().count() + w.chars().count() + 3)
                .sum::<usize>()
    };
    let mut kept: Vec<(&str, &str)> = keys.to_vec();
    for drop in DROPPED_FIRST {
        if len(&kept) <= width as usize + 2 {
            break;
        }
        kept.retain(|(k, _)| k != drop);
    }
    let mut spans = vec![Span::styled("?", theme.key()), Span::raw(" help  ")];
    for (k, what) in kept {
        spans.push(Span::styled(k, theme.key()));
        spans.push(Span::raw(format!(" {what}  ")));
    }
    Line::from(spans)
}

pub struct HelpOverlay {
    pub title: &'static str,
    pub keys: Keys,
    pub theme: Theme,
}

impl Widget for HelpOverlay {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let t = self.theme;
        let rows = self.keys.len() + GLOBAL.len() + 3;
        let w = area.width.saturating_sub(4).min(72);
        let h = (rows as u16 + 2).min(area.height);
        let popup = Rect {
            x: area.x + (area.width - w) / 2,
            y: area.y + (area.height - h) / 2,
            width: w,
            height: h,
        };
        Clear.render(popup, buf);
        let kw = self
            .keys
            .iter()
            .chain(GLOBAL)
            .map(|k| k.0.chars().count())
            .max()
            .unwrap_or(0);
        let mut lines = vec![Line::styled(self.title, t.title())];
        for (k, what) in self.keys.iter().chain(GLOBAL) {
            lines.push(Line::from(vec![
                Span::styled(format!("{k:<kw$}  "), t.key()),
                Span::raw(*what),
            ]));
        }
        lines.push(Line::raw(""));
        lines.push(Line::styled("? or Esc closes this help", t.dim()));
        Paragraph::new(lines)
            .wrap(Wrap { trim: false })
            .block(Block::bordered().title(Span::styled(" keys ", t.title())))
            .render(popup, buf);
    }
}
