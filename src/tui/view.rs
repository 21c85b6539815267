//! Drawing the App: a header line, the current screen, a footer (prompt, message or key
//! hints) and the help overlay. `impl Widget for &App`, so screens render to any backend.

use super::app::{App, Mode, PromptKind};
use super::chain_view::ChainView;
use super::form::FormView;
use super::gas_view::GasView;
use super::help::{self, HelpOverlay};
use super::live::LiveState;
use super::picker::PickerView;
use super::replay::{PLAY_SPEEDS, Replay};
use super::series::num;
use super::theme::Theme;
use crate::run::EndReason;
use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Widget, Wrap};

pub const MIN_W: u16 = 40;
pub const MIN_H: u16 = 10;

impl Widget for &App {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let t = self.theme;
        if area.width < MIN_W || area.height < MIN_H {
            let msg = format!(
                "grainline needs at least {MIN_W}x{MIN_H} (this is {}x{}); q quits",
                area.width, area.height
            );
            Paragraph::new(msg)
                .wrap(Wrap { trim: true })
                .render(area, buf);
            return;
        }
        let short = match self.mode {
            Mode::Picker => help::PICKER_HINTS,
            Mode::Form => help::FORM_HINTS,
            Mode::Live if self.live.as_ref().is_some_and(|r| !r.state.is_chain()) => {
                help::GAS_HINTS
            }
            Mode::Live => help::CHAIN_HINTS,
            Mode::Replay => help::REPLAY_HINTS,
        };
        let footer = self.footer(short, area.width);
        // A long message (a scene error, as the CLI words it) wraps in full (up to a third
        // of the screen).
        let foot_h = if self.message.is_some() {
            let rows = super::form::wrapped_rows(&footer.to_string(), area.width as usize);
            (rows as u16).clamp(1, (area.height / 3).max(3))
        } else {
            1
        };
        // A live run: the recording's line above the hints.
        // The `o` prompt: recordings there, or what Tab matched, above it.
        let rec = match (self.mode, &self.live, &self.listing) {
            (Mode::Live, Some(r), _) => Some(super::footer::rec_line(r, area.width, t)),
            (_, _, Some(l)) if self.prompt.is_some() => {
                Some(Line::styled(format!(" {l}"), t.dim()))
            }
            _ => None,
        };
        let [head, body, rec_row, foot] = Layout::vertical([
            Constraint::Length(1),
            Constraint::Min(0),
            Constraint::Length(rec.is_some() as u16),
            Constraint::Length(foot_h),
        ])
        .areas(area);
        if let Some(line) = rec {
            Paragraph::new(line).render(rec_row, buf);
        }
        let (title, keys): (Line, help::Keys) = match self.mode {
            Mode::Picker => (
                Line::styled(" grainline · choose a scene", t.title()),
                help::PICKER,
            ),
            Mode::Form => (
                Line::styled(" grainline · parameters (validated like --set)", t.title()),
                help::FORM,
            ),
            Mode::Live => (
                self.live.as_ref().map_or(Line::raw(""), |r| {
                    live_header(&r.state, r.crashed.as_deref(), t, area.width)
                }),
                help::LIVE,
            ),
            Mode::Replay => (
                self.replay
                    .as_ref()
                    .map_or(Line::raw(""), |r| replay_header(r, t, area.width)),
                help::REPLAY,
            ),
        };
        Paragraph::new(title).render(head, buf);
        match self.mode {
            Mode::Picker => PickerView {
                picker: &self.picker,
                theme: t,
            }
            .render(body, buf),
            Mode::Form => {
                if let Some(f) = &self.form {
                    FormView { form: f, theme: t }.render(body, buf)
                }
            }
            Mode::Live => {
                if let Some(r) = &self.live {
                    state_view(&r.state, body, buf, t)
                }
            }
            Mode::Replay => {
                if let Some(r) = &self.replay {
                    let lines = replay_summary(r, t);
                    let [main, verify] = Layout::vertical([
                        Constraint::Min(0),
                        Constraint::Length(lines.len() as u16),
                    ])
                    .areas(body);
                    state_view(&r.view, main, buf, t);
                    Paragraph::new(lines).render(verify, buf);
                }
            }
        }
        let footer = Paragraph::new(footer);
        let footer = if foot_h > 1 {
            footer.wrap(Wrap { trim: false })
        } else {
            footer
        };
        footer.render(foot, buf);
        if self.help {
            let title = match self.mode {
                Mode::Picker => "scene picker",
                Mode::Form => "parameter form",
                Mode::Live => "live run",
                Mode::Replay => "replay",
            };
            HelpOverlay {
                title,
                keys,
                theme: t,
            }
            .render(area, buf);
        }
    }
}

impl App {
    fn footer(&self, keys: help::Keys, width: u16) -> Line<'static> {
        let t = self.theme;
        if let Some(p) = &self.prompt {
            let label = match p.kind {
                PromptKind::OpenPath => "open scene or .mcap: ",
                PromptKind::Steer => {
                    let chain = self.live.as_ref().is_none_or(|r| r.state.is_chain());
                    if chain {
                        "change (pace=, rate=): "
                    } else {
                        "change (t_left=, t_right=, gamma=, pace=, rate=): "
                    }
                }
                PromptKind::Jump => "jump to step or t=TIME: ",
                PromptKind::FormSet => "set key=value: ",
            };
            return Line::from(vec![
                Span::styled(label, t.key()),
                Span::raw(format!("{}▏", p.text)),
            ]);
        }
        if let Some((m, err)) = &self.message {
            return Line::styled(m.clone(), if *err { t.bad() } else { t.good() });
        }
        if let Some(e) = self
            .live
            .as_ref()
            .and_then(|r| r.state.status.sink_errors.last())
        {
            // A recording that stopped is data lost: red, not the yellow of a warning.
            let failed = e.contains(crate::record::RECORDING_FAILED)
                || e.contains(crate::record::RECORDING_STOPPED);
            return Line::styled(e.clone(), if failed { t.bad() } else { t.warn() });
        }
        help::hints(keys, t, width)
    }
}

fn state_view(s: &LiveState, area: Rect, buf: &mut Buffer, t: Theme) {
    if s.is_chain() {
        ChainView { state: s, theme: t }.render(area, buf)
    } else {
        GasView { state: s, theme: t }.render(area, buf)
    }
}

fn live_header(s: &LiveState, crashed: Option<&str>, t: Theme, width: u16) -> Line<'static> {
    let st = &s.status;
    let (state, style) = match (&st.end, crashed) {
        (_, Some(msg)) => (format!("■ crashed: {msg}"), t.bad()),
        (Some(end), _) => match &end.reason {
            EndReason::Finished => ("■ finished".to_string(), t.good()),
            EndReason::Interrupted => ("■ stopped".to_string(), t.warn()),
            EndReason::Unstable(why) => (format!("■ unstable: {why}"), t.bad()),
        },
        _ if st.paused => ("⏸ paused".to_string(), t.warn()),
        _ => ("▶ running".to_string(), t.good()),
    };
    let unit = if s.is_chain() { "steps" } else { "events" };
    let rec = if st.recording {
        "● rec"
    } else {
        "○ rec off"
    };
    let name = format!(" {} ", s.loaded.scene.name);
    let rest = |speed: String, step: bool, with_rec: bool| {
        let step = if step {
            format!(" · step {}", st.index)
        } else {
            String::new()
        };
        let rec = if with_rec {
            format!(" · {rec}")
        } else {
            String::new()
        };
        format!(" · t {} · {speed}{step}{rec}", num(st.t))
    };
    // Narrow: the speed's short form, then no step number (the readouts have it), then no
    // recording state (the recording line above the footer says it in full).
    let used = name.chars().count() + state.chars().count();
    let fits = |s: &String| used + s.chars().count() <= width as usize;
    let tail = [
        rest(s.speed.label(unit), true, true),
        rest(s.speed.short(), true, true),
        rest(s.speed.short(), false, true),
        rest(s.speed.short(), false, false),
    ]
    .into_iter()
    .find(fits)
    .unwrap_or_else(|| rest(s.speed.short(), false, false));
    Line::from(vec![
        Span::styled(name, t.title()),
        Span::styled(state, style),
        Span::raw(tail),
    ])
}

fn replay_header(r: &Replay, t: Theme, width: u16) -> Line<'static> {
    let n = r.source.len();
    let st = &r.view.status;
    let play = format!(
        "{} {} fr/s",
        if r.playing { "▶" } else { "⏸" },
        num(PLAY_SPEEDS[r.speed])
    );
    let (v, short, vs) = match r.source.verified(r.pos) {
        Some(true) => ("✓ verified", "✓", t.good()),
        Some(false) => ("✗ MISMATCH", "✗ MISMATCH", t.bad()),
        None if r.source.verifying() => ("… verifying", "…", t.warn()),
        None => ("· not verified", "·", t.dim()),
    };
    let name = format!(" replay {} ", r.view.loaded.scene.name);
    let frame = format!(" · frame {}/{n}", r.pos + 1);
    let tail = |frame: &str| format!(" · t {}{frame} · step {} · {play}", num(st.t), st.index);
    // Narrow: the verdict's words go first (the line below the views says it in full),
    // then the frame count; step and fr/s stay.
    let options = [
        (name.clone(), v, tail(&frame)),
        (name.clone(), short, tail(&frame)),
        (name.clone(), short, tail("")),
        (" replay ".to_string(), short, tail("")),
    ];
    let fits = |o: &(String, &str, String)| {
        o.0.chars().count() + o.1.chars().count() + o.2.chars().count() <= width as usize
    };
    let (name, v, tail) = options
        .iter()
        .find(|o| fits(o))
        .unwrap_or(&options[3])
        .clone();
    Line::from(vec![
        Span::styled(name, t.title()),
        Span::styled(v.to_string(), vs),
        Span::raw(tail),
    ])
}

/// The verification verdict, and (when there is one) the latest change up to this frame.
fn replay_summary(r: &Replay, t: Theme) -> Vec<Line<'static>> {
    let verified = match (r.source.first_mismatch(), r.source.verified(r.last())) {
        (Some(i), _) => Span::styled(
            format!(
                " first mismatch at frame {} (step {})",
                i + 1,
                r.source.frame(i).index()
            ),
            t.bad(),
        ),
        (None, Some(true)) => {
            Span::styled(format!(" all {} frames verified", r.source.len()), t.good())
        }
        _ if r.source.verifying() => Span::styled(
            " verifying against a fresh re-simulation…".to_string(),
            t.warn(),
        ),
        _ => match r.source.verify_error() {
            Some(e) => Span::styled(format!(" cannot verify: {e}"), t.bad()),
            None => Span::styled(
                " not verified (grainline verify checks it)".to_string(),
                t.dim(),
            ),
        },
    };
    let mut lines = vec![Line::from(verified)];
    if let Some(c) = r.view.changes.last() {
        let n = r.view.changes.len();
        let label = if n == 1 {
            " change: ".to_string()
        } else {
            format!(" {n} changes, latest: ")
        };
        lines.push(Line::from(vec![
            Span::styled(label, t.dim()),
            Span::raw(c.clone()),
        ]));
    }
    lines
}
