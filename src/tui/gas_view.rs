//! The live gas view: heat rates at the hot and cold walls and the dissipation rate as
//! sparklines, the energy ledger, ⟨ρ²⟩, collisions/s and the temperature profile as bars.

use super::columns;
use super::live::LiveState;
use super::panels::{self, opt};
use super::series::num;
use super::theme::Theme;
use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::text::Span;
use ratatui::widgets::{Block, Paragraph, Widget};

pub struct GasView<'a> {
    pub state: &'a LiveState,
    pub theme: Theme,
}

impl Widget for GasView<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let (s, t) = (self.state, self.theme);
        let prof_h = if area.height >= 16 { 7 } else { 5 };
        let [top, prof] =
            Layout::vertical([Constraint::Min(4), Constraint::Length(prof_h)]).areas(area);
        let num_w = if top.width >= 70 { 30 } else { 25 };
        let [plot, nums] =
            Layout::horizontal([Constraint::Min(10), Constraint::Length(num_w)]).areas(top);

        let block =
            Block::bordered().title(Span::styled(" wall heat & dissipation rates ", t.title()));
        let inner = block.inner(plot);
        block.render(plot, buf);
        let parts = Layout::vertical([Constraint::Ratio(1, 3); 3]).split(inner);
        panels::spark(buf, parts[0], "Q_hot", &s.q_hot, None, t);
        panels::spark(buf, parts[1], "Q_cold", &s.q_cold, None, t);
        panels::spark(buf, parts[2], "dissip.", &s.dis_rate, None, t);

        let block = Block::bordered().title(Span::styled(" energy ledger ", t.title()));
        let inner = block.inner(nums);
        block.render(nums, buf);
        let st = &s.status;
        let rate = s.speed.short();
        // What is steered first (a short terminal keeps it); rates say their clock:
        // collisions per unit of simulated time, events per wall second.
        let rows = [
            (
                "T_left|T_right",
                s.walls.map(|(l, r)| format!("{} | {}", num(l), num(r))),
            ),
            ("γ", s.gamma.map(num).or(Some("0 (elastic)".into()))),
            ("E_inj hot", opt(s.wall_energy("inj", true))),
            ("E_abs hot", opt(s.wall_energy("abs", true))),
            ("E_inj cold", opt(s.wall_energy("inj", false))),
            ("E_abs cold", opt(s.wall_energy("abs", false))),
            ("E_dis", opt(s.live("e_dis"))),
            ("⟨ρ²⟩", opt(s.live("rho2"))),
            (
                "coll. / sim t",
                opt(s.live("collisions_per_s").or(s.live("collision_rate"))),
            ),
            (
                "t0/τ_free",
                match s.loaded.scene.gas() {
                    Some(g) => crate::run::dilute_check::cell(&g.gas, s.live("diluteness"), num),
                    None => opt(s.live("diluteness")),
                },
            ),
            ("events / wall s", Some(num(st.steps_per_s))),
            ("speed cap", Some(rate)),
        ];
        // The header shows the simulated time. A replay has no wall-clock rate or speed cap
        // of its own.
        let rows = if s.replay { &rows[..10] } else { &rows[..] };
        panels::readouts(buf, inner, rows, t);

        profile_view(buf, prof, &st.snapshot.profile, s.walls, t);
    }
}

/// The temperature profile T(x) per bin as bars from zero, walls' temperatures on the axis.
pub fn profile_view(
    buf: &mut Buffer,
    area: Rect,
    profile: &[f64],
    walls: Option<(f64, f64)>,
    t: Theme,
) {
    let finite = profile.iter().copied().filter(|v| v.is_finite());
    let tmax = finite.clone().fold(f64::NEG_INFINITY, f64::max);
    let tmin = finite.fold(f64::INFINITY, f64::min);
    // A bulk gradient of a few percent would vanish in bars from zero: draw from a base a
    // little under the minimum, and say so in the title.
    let base = if tmax > tmin {
        (tmin - 0.25 * (tmax - tmin)).max(0.0)
    } else {
        0.0
    };
    let title = format!(
        " temperature ⟨v²⟩ · {} bins · {} … {} · bars from {} ",
        profile.len(),
        num(tmin),
        num(tmax),
        num(base)
    );
    let block = Block::bordered().title(Span::styled(title, t.title()));
    let inner = block.inner(area);
    block.render(area, buf);
    if inner.height < 2 || profile.is_empty() {
        Paragraph::new("no profile yet")
            .style(t.dim())
            .render(inner, buf);
        return;
    }
    let bars = Rect {
        height: inner.height - 1,
        ..inner
    };
    let shifted: Vec<f64> = profile.iter().map(|v| v - base).collect();
    columns::draw(buf, bars, &shifted, tmax - base, t.bars(), None);
    let y = inner.y + inner.height - 1;
    let (l, r) = match walls {
        Some((l, r)) => (format!("x=0 T={}", num(l)), format!("T={} x=L", num(r))),
        None => ("x=0".into(), "x=L".into()),
    };
    // The bars fill whole cells: the right label ends under the last bar, not the edge.
    let cell_w = (inner.width as usize / profile.len()).max(1);
    let used = (cell_w * profile.len()).min(inner.width as usize) as u16;
    let rw = r.chars().count() as u16;
    let rx = (inner.x + used.saturating_sub(rw)).max(inner.x + l.chars().count() as u16 + 1);
    buf.set_string(inner.x, y, &l, t.dim());
    if rx + rw <= inner.x + inner.width {
        buf.set_string(rx, y, &r, t.dim());
    }
}
