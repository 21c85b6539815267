//! The live footer's recording line: which file the run records to, its size and the free
//! space of its disk (yellow when low, red once the recording stopped or failed).

use super::live::{LiveRun, RecLine};
use super::theme::Theme;
use crate::record::estimate::human;
use ratatui::style::Style;
use ratatui::text::{Line, Span};

/// One line, cut to `width` by dropping the folder of the path, then the key hint.
pub fn rec_line(run: &LiveRun, width: u16, t: Theme) -> Line<'static> {
    let on = run.state.status.recording;
    let Some(rec) = &run.rec else {
        return Line::styled(" ○ this run is not recorded", t.dim());
    };
    let (mark, style, tail, key) = describe(rec, on, t);
    let file = std::path::Path::new(&rec.path)
        .file_name()
        .map_or(rec.path.clone(), |f| f.to_string_lossy().into_owned());
    let build = |path: &str, key: &str| format!(" {mark} {path} · {}{tail}{key}", human_size(rec));
    let text = [build(&rec.path, key), build(&file, key), build(&file, "")]
        .into_iter()
        .find(|s| s.chars().count() <= width as usize)
        .unwrap_or_else(|| build(&file, ""));
    Line::from(Span::styled(text, style))
}

fn human_size(rec: &RecLine) -> String {
    human(rec.bytes as f64)
}

/// Mark, style, what follows the size, and the key that changes it.
fn describe(rec: &RecLine, on: bool, t: Theme) -> (&'static str, Style, String, &'static str) {
    if let Some(e) = &rec.error {
        let what = if e.starts_with(crate::record::RECORDING_STOPPED) {
            " · stopped (disk nearly full), file finished"
        } else {
            " · FAILED"
        };
        return ("■ rec", t.bad(), what.to_string(), "");
    }
    let free = rec.space.map(|s| {
        if s.low() {
            (
                format!(
                    " · disk {} free, stops below {}",
                    human(s.free as f64),
                    human(s.reserve as f64)
                ),
                true,
            )
        } else {
            (format!(" · {} free", human(s.free as f64)), false)
        }
    });
    let (free, low) = free.unwrap_or_default();
    let style = if low { t.warn() } else { t.dim() };
    if on {
        ("● rec", style, free, " · R pause")
    } else {
        ("○ rec off", style, free, " · R resume")
    }
}
