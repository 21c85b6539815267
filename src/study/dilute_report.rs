//! The diluteness study as text (the convergence table) and as a plot: the soft engine's
//! relative difference from the event engine against t0/τ_free, and what it costs.

use super::accuracy_dilute::{DiluteStudy, Measured};
use super::svg::{Plot, Series};
use std::fmt::Write;

fn pm(m: f64, se: f64) -> String {
    format!("{m:.4} ± {se:.4}")
}

fn row(out: &mut String, label: &str, m: &Measured, ev: &Measured, extra: &str) {
    let _ = writeln!(
        out,
        "| {label} | {} | {} | {} | {} | {:.3} | {:.3e} | {:.3e} | {extra} |",
        pm(m.q_cold.mean, m.q_cold.stderr),
        pm(m.mean_t.mean, m.mean_t.stderr),
        pm(m.q_hot.mean, m.q_hot.stderr),
        pm(m.dis_rate.mean, m.dis_rate.stderr),
        m.diluteness.mean,
        m.wall_per_time,
        ev.wall_per_time,
    );
}

/// The convergence table per model (markdown), thresholds and the presets' ratios.
pub fn text(s: &DiluteStudy) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{}: N = {}, L = {}, {} seeds × t_end = {} (warm-up discarded), soft dt = t0/{}",
        s.scene, s.grains, s.length, s.seeds, s.t_end, s.steps_per_contact
    );
    for m in &s.models {
        let _ = writeln!(
            out,
            "\n{} (γ = {}, γ·t0 = {:.4e}, every row the same map)\n",
            m.model, m.gamma, m.gamma_t0
        );
        let _ = writeln!(
            out,
            "| engine, t0 | Q_cold | mean T | Q_hot | dissipation rate | t0/τ_free | wall s per unit t | event's wall s per unit t | Δ Q_cold, Δ T (rel., ± SE) |"
        );
        let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|");
        row(&mut out, "event", &m.event, &m.event, "—");
        for r in m.rows.iter().chain(&m.integrator_check) {
            let label = if m
                .integrator_check
                .as_ref()
                .is_some_and(|c| std::ptr::eq(c, r))
            {
                format!("soft {:.4} (dt/2)", r.t0)
            } else {
                format!("soft {:.4}", r.t0)
            };
            let extra = format!(
                "{:+.3} ± {:.3}, {:+.3} ± {:.3}{}",
                r.rel_q_cold,
                r.rel_q_cold_se,
                r.rel_mean_t,
                r.rel_mean_t_se,
                if r.agrees { " ✓" } else { "" }
            );
            row(&mut out, &label, &r.soft, &m.event, &extra);
        }
        let say = |r: Option<f64>| {
            r.map_or("at no ratio studied".to_string(), |r| {
                format!("for t0/τ_free ≤ {r:.3}")
            })
        };
        let _ = writeln!(
            out,
            "\nwithin 2 SE (there and at every smaller ratio studied): Q_cold and mean T {}; Q_cold {}; mean T {}",
            say(m.agrees_below),
            say(m.q_cold_agrees_below),
            say(m.mean_t_agrees_below)
        );
    }
    if !s.presets.is_empty() {
        let _ = writeln!(out, "\nthesis presets (event engine, measured t0/τ_free):");
        for p in &s.presets {
            let _ = writeln!(out, "  {:<20} {:.2}", p.name, p.diluteness);
        }
    }
    speed(&mut out, &s.speed);
    if s.interrupted {
        let _ = writeln!(out, "\ninterrupted: the study is incomplete");
    }
    out
}

/// The speed table at N = L = 1000, with ratios to the event engine and to the C peer.
fn speed(out: &mut String, rows: &[super::dilute_speed::SpeedRow]) {
    if rows.is_empty() {
        return;
    }
    let _ = writeln!(
        out,
        "\nspeed at the thesis' scale ({}, N = L = 1000, one run each, one core; soft dt = t0/20):\n",
        super::dilute_speed::SCENE
    );
    let _ = writeln!(
        out,
        "| run | wall s | collisions | collisions/s | wall s per unit t | × event's wall per unit t | × peer's collisions/s |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|");
    let ev = rows.first().and_then(|r| r.wall_per_time);
    let peer = rows
        .iter()
        .find(|r| r.sim_time.is_none())
        .map(|r| r.collisions_per_s);
    for r in rows {
        let per = r.wall_per_time.map_or("—".into(), |w| format!("{w:.3e}"));
        let x_ev = match (r.wall_per_time, ev) {
            (Some(w), Some(e)) => format!("{:.1}", w / e),
            _ => "—".into(),
        };
        let x_peer = peer.map_or("— (no --peer)".into(), |p| {
            format!("{:.4}", r.collisions_per_s / p)
        });
        let _ = writeln!(
            out,
            "| {} | {:.3} | {} | {:.3e} | {per} | {x_ev} | {x_peer} |",
            r.what, r.wall_s, r.collisions, r.collisions_per_s
        );
    }
}

/// Two panels in one SVG: relative differences (± 2 SE) vs t0/τ_free, and wall time per unit
/// simulated time vs t0/τ_free (soft) with the event engine's as a level.
pub fn svg(s: &DiluteStudy) -> String {
    let mut diff = Plot {
        title: format!(
            "soft − event, relative, ±2 SE ({}, N = {}, {} seeds)",
            s.scene, s.grains, s.seeds
        ),
        x_label: "t0 / τ_free".into(),
        y_label: "(soft − event) / event".into(),
        log_x: true,
        log_y: false,
        series: Vec::new(),
    };
    let mut errs = Vec::new();
    let mut cost = Plot {
        title: "what it costs".into(),
        x_label: "t0 / τ_free".into(),
        y_label: "wall s per unit simulated time".into(),
        log_x: true,
        log_y: true,
        series: Vec::new(),
    };
    let mut lo_hi = (f64::INFINITY, 0.0f64);
    for m in &s.models {
        let short = if m.model.starts_with("momentum-c") {
            "M"
        } else {
            "D"
        };
        let pts = |f: &dyn Fn(&super::accuracy_dilute::SoftRow) -> (f64, f64)| {
            m.rows.iter().map(f).collect::<Vec<_>>()
        };
        diff.series.push(Series {
            label: format!("{short}: Q_cold"),
            points: pts(&|r| (r.soft.diluteness.mean, r.rel_q_cold)),
            line: true,
        });
        errs.push(m.rows.iter().map(|r| 2.0 * r.rel_q_cold_se).collect());
        diff.series.push(Series {
            label: format!("{short}: mean T"),
            points: pts(&|r| (r.soft.diluteness.mean, r.rel_mean_t)),
            line: true,
        });
        errs.push(m.rows.iter().map(|r| 2.0 * r.rel_mean_t_se).collect());
        for r in &m.rows {
            lo_hi = (
                lo_hi.0.min(r.soft.diluteness.mean),
                lo_hi.1.max(r.soft.diluteness.mean),
            );
        }
        cost.series.push(Series {
            label: format!("{short}: soft"),
            points: pts(&|r| (r.soft.diluteness.mean, r.soft.wall_per_time)),
            line: true,
        });
    }
    for m in &s.models {
        let short = if m.model.starts_with("momentum-c") {
            "M"
        } else {
            "D"
        };
        cost.series.push(Series {
            label: format!("{short}: event"),
            points: vec![
                (lo_hi.0, m.event.wall_per_time),
                (lo_hi.1, m.event.wall_per_time),
            ],
            line: true,
        });
    }
    diff.series.push(Series {
        label: "0".into(),
        points: vec![(lo_hi.0, 0.0), (lo_hi.1, 0.0)],
        line: true,
    });
    let a = strip(&diff.to_svg_with_errors(&errs));
    let b = strip(&cost.to_svg());
    let (w, h) = (size(&a, "width"), size(&a, "height"));
    let (w2, h2) = (size(&b, "width"), size(&b, "height"));
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\">\n<svg x=\"0\" y=\"0\">{a}</svg>\n<svg x=\"0\" y=\"{h}\">{b}</svg>\n</svg>\n",
        w.max(w2),
        h + h2
    )
}

/// The inner SVG without an XML declaration (nested documents may not carry one).
fn strip(svg: &str) -> String {
    match svg.find("<svg") {
        Some(i) => svg[i..].to_string(),
        None => svg.to_string(),
    }
}

fn size(svg: &str, attr: &str) -> f64 {
    let key = format!("{attr}=\"");
    svg.find(&key)
        .and_then(|i| {
            let rest = &svg[i + key.len()..];
            rest[..rest.find('"')?].parse().ok()
        })
        .unwrap_or(600.0)
}
