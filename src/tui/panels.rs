//! Pieces every view shares: a labelled sparkline over a whole-run history, and a column of
//! name/value readouts that shows "–" for numbers the engine does not provide.

use super::series::{self, History, SCALE};
use super::theme::Theme;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Sparkline, Widget};

/// Row 0: title, latest value and the range the bars stand for; below: the bars.
/// `fixed` gives an explicit [0, hi] range (e.g. grain 0 … N) instead of the data's.
pub fn spark(
    buf: &mut Buffer,
    area: Rect,
    title: &str,
    hist: &History,
    fixed: Option<f64>,
    theme: Theme,
) {
    if area.height == 0 {
        return;
    }
    let (cols, span) = hist.columns(area.width as usize);
    let mut b = series::bars(&cols);
    if let Some(hi) = fixed
        && b.base == 0.0
        && hi > 0.0
    {
        b.data = cols
            .iter()
            .map(|v| ((v / hi).clamp(0.0, 1.0) * SCALE as f64).round() as u64)
            .collect();
        b.hi = hi;
    }
    let now = hist.last().map_or("–".to_string(), |(_, v)| series::num(v));
    let label = if hist.is_empty() {
        format!("{title}: no data")
    } else {
        // The range matters more than the time axis: add pieces while they fit.
        let mut l = format!("{title} {now}");
        let fits = |l: &str, p: &str| l.chars().count() + p.chars().count() <= area.width as usize;
        let full = format!("  {}", series::range_label(&b));
        let short = format!(" {}…{}", series::num(b.base), series::num(b.hi));
        if fits(&l, &full) {
            l.push_str(&full);
            let time = format!("  t 0 … {}", series::num(span));
            if fits(&l, &time) {
                l.push_str(&time);
            }
        } else if fits(&l, &short) {
            l.push_str(&short);
        }
        l
    };
    Paragraph::new(Line::from(vec![Span::styled(label, theme.title())]))
        .render(Rect { height: 1, ..area }, buf);
    if area.height > 1 {
        let bars_area = Rect {
            y: area.y + 1,
            height: area.height - 1,
            ..area
        };
        Sparkline::default()
            .data(&b.data)
            .max(SCALE)
            .style(theme.bars())
            .render(bars_area, buf);
    }
}

/// "name  value" rows; `None` values show as "–". Values are never cut: in a narrow
/// column a row's label padding (then the label) gives way to its value.
pub fn readouts(buf: &mut Buffer, area: Rect, rows: &[(&str, Option<String>)], theme: Theme) {
    let w = rows.iter().map(|r| r.0.chars().count()).max().unwrap_or(0);
    let lines: Vec<Line> = rows
        .iter()
        .map(|(k, v)| {
            let v = v.clone().unwrap_or_else(|| "–".into());
            let room = (area.width as usize).saturating_sub(v.chars().count() + 1);
            let pad = w.min(room);
            let k: String = k.chars().take(pad).collect();
            Line::from(vec![
                Span::styled(format!("{k:<pad$} "), theme.dim()),
                Span::raw(v),
            ])
        })
        .collect();
    Paragraph::new(lines).render(area, buf);
}

/// A number or "–".
pub fn opt(v: Option<f64>) -> Option<String> {
    v.map(series::num)
}
