//! The live chain view: pulse position vs time, pulse speed against the BCA prediction,
//! energy drift, throughput, and the grains as a strip with the pulse highlighted.

use super::columns;
use super::live::LiveState;
use super::panels::{self, opt};
use super::series::{self, num};
use super::theme::Theme;
use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::text::Span;
use ratatui::widgets::{Block, Paragraph, Widget};

pub struct ChainView<'a> {
    pub state: &'a LiveState,
    pub theme: Theme,
}

impl Widget for ChainView<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let (s, t) = (self.state, self.theme);
        let grains = s.loaded.scene.chain().map_or(0, |c| c.chain.grains);
        let strip_h = if area.height >= 16 { 7 } else { 5 };
        let [top, strip] =
            Layout::vertical([Constraint::Min(4), Constraint::Length(strip_h)]).areas(area);
        let num_w = if top.width >= 70 { 30 } else { 26 };
        let [plot, nums] =
            Layout::horizontal([Constraint::Min(10), Constraint::Length(num_w)]).areas(top);

        let block = Block::bordered().title(Span::styled(" pulse position ", t.title()));
        let inner = block.inner(plot);
        block.render(plot, buf);
        // From grain 0 to a round number above the farthest pulse so far (at most N): the
        // ramp uses the chart's height however far the pulse has come.
        let hi = s.pulse.max().map_or(grains as f64, |m| {
            series::nice_ceiling(m).min(grains as f64)
        });
        panels::spark(buf, inner, "grain", &s.pulse, Some(hi.max(1.0)), t);

        let block = Block::bordered().title(Span::styled(" pulse vs BCA ", t.title()));
        let inner = block.inner(nums);
        block.render(nums, buf);
        let st = &s.status;
        let rel = s.live("rel_error");
        let rate = s.speed.short();
        let mut rows = vec![
            (
                "pulse grain",
                s.pulse_grain().map(|p| format!("{} / {grains}", num(p))),
            ),
            ("speed", opt(s.live("pulse_speed"))),
            ("BCA speed", opt(s.live("bca_speed"))),
            ("rel. error", rel.map(|r| format!("{} %", num(r * 100.0)))),
            super::wave_line::predicted_row(s),
            ("energy", opt(s.live("energy"))),
            ("drift", opt(s.live("energy_drift"))),
            ("step", Some(st.index.to_string())),
            ("steps/s", Some(num(st.steps_per_s))),
            ("grain-steps/s", Some(num(st.grain_steps_per_s))),
            ("speed cap", Some(rate)),
            super::wave_line::vs_wave_row(s),
        ];
        // Damped chains: peak velocity vs the dissipative BCA, E_dis and balance (after the
        // conservative BCA's rows, so they fit at 80x24).
        let damped = super::chain_damped_rows::rows(s);
        if !damped.is_empty() {
            // The exact-wave prediction is for conservative chains: a damped pulse decays.
            rows.retain(|r| !matches!(r.0, "predicted" | "vs exact wave"));
        }
        rows.splice(4..4, damped);
        // The header shows the simulated time; a replay has no wall-clock rate or cap.
        if s.replay {
            rows.retain(|r| !matches!(r.0, "steps/s" | "grain-steps/s" | "speed cap"));
        }
        panels::readouts(buf, inner, &rows, t);

        let n = (st.snapshot.extent as usize).max(grains);
        strip_view(buf, strip, &st.snapshot.velocities, n, s.pulse_grain(), t);
    }
}

/// |velocity| along the chain, downsampled to the width (each cell the fastest grain it
/// covers), the pulse's cell highlighted, grain numbers on the axis row. `velocities` may be
/// a decimated snapshot of a chain of `grains` grains (entry k: grains [k·grains/m, …)).
pub fn strip_view(
    buf: &mut Buffer,
    area: Rect,
    velocities: &[f64],
    grains: usize,
    pulse: Option<f64>,
    t: Theme,
) {
    let vmax = velocities.iter().fold(
        0.0f64,
        |m, v| if v.is_finite() { m.max(v.abs()) } else { m },
    );
    let title = format!(" |v| along the chain · max {} ", num(vmax));
    let block = Block::bordered().title(Span::styled(title, t.title()));
    let inner = block.inner(area);
    block.render(area, buf);
    if inner.height < 2 || velocities.is_empty() {
        Paragraph::new("no snapshot yet")
            .style(t.dim())
            .render(inner, buf);
        return;
    }
    let m = velocities.len();
    let n = grains.max(m);
    let cols = columns::downsample_max_abs(velocities, inner.width as usize);
    let cell_w = (inner.width as usize / cols.len()).max(1);
    // The pulse grain's entry (its run of grains), then that entry's column.
    let entry = |p: f64| (p as usize).saturating_sub(1) * m / n;
    let hl = pulse.map(|p| columns::column_of(entry(p), m, cols.len()));
    let bars = Rect {
        height: inner.height - 1,
        ..inner
    };
    columns::draw(buf, bars, &cols, vmax, t.bars(), hl.map(|h| (h, t.pulse())));
    let axis_y = inner.y + inner.height - 1;
    // The pulse's label wins over the end labels it would overlap.
    let label = hl.map(|h| {
        let text = format!("▲{}", num(pulse.unwrap_or(0.0)));
        let w = text.chars().count() as u16;
        let x = (inner.x + (h * cell_w) as u16).min(inner.x + inner.width.saturating_sub(w));
        (x, w, text)
    });
    let (lo, hi) = label
        .as_ref()
        .map_or((u16::MAX, 0), |(x, w, _)| (*x, *x + *w));
    let right = format!("{n}");
    let rx = inner.x + inner.width.saturating_sub(right.len() as u16);
    if lo > inner.x + 1 {
        buf.set_string(inner.x, axis_y, "1", t.dim());
    }
    if hi < rx {
        buf.set_string(rx, axis_y, &right, t.dim());
    }
    if let Some((x, _, text)) = label {
        buf.set_string(x, axis_y, &text, t.pulse());
    }
}
