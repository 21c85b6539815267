//! `grainline run SCENE --headless` without `--json`: a short aligned summary for a person,
//! headline numbers first, ~4 significant digits (the TUI's formatting), with units.
//! Everything else is in `--json`, whose keys this does not touch.

use crate::tui::series::num;
use serde_json::Value;

/// The summary of one run's JSON (`run --json`'s object) as lines.
pub fn lines(name: &str, v: &Value) -> Vec<String> {
    let f = |k: &str| v.get(k).and_then(Value::as_f64);
    let n = |k: &str| f(k).map_or("–".to_string(), num);
    let end = v.get("end").map_or("finished".to_string(), end_word);
    let t = f("t").or(f("time")).map_or("–".into(), num);
    let mut rows: Vec<(String, String, String)> = Vec::new();
    let mut row = |a: &str, b: String, c: &str| rows.push((a.into(), b, c.into()));
    let gas = v.get("collisions").is_some();
    if !gas {
        let grains = f("grains").unwrap_or(0.0);
        let window = v
            .get("fit_window")
            .and_then(Value::as_array)
            .filter(|w| w.len() == 2)
            .map(|w| {
                let g = |i: usize| w[i].as_f64().unwrap_or(0.0);
                // The window is [first, last) 0-based: grains first+1 … last, 1-based.
                format!(
                    "grains per unit time (fit over grains {}…{})",
                    num(g(0) + 1.0),
                    num(g(1))
                )
            })
            .unwrap_or_else(|| "grains per unit time".into());
        row("pulse speed", n("pulse_speed"), &window);
        row("BCA speed", n("bca_speed"), "grains per unit time");
        row(
            "error vs BCA",
            f("rel_error").map_or("–".into(), |r| format!("{} %", num(r * 100.0))),
            "|BCA − pulse| / BCA",
        );
        row(
            "energy drift",
            n("energy_drift"),
            &format!("(E − E0)/E0 at the end; largest {}", n("max_energy_drift")),
        );
        row(
            "pulse at grain",
            f("pulse_grain").map_or("–".into(), |p| num(p + 1.0)),
            &format!("of {} (1-based; JSON pulse_grain is 0-based)", num(grains)),
        );
        row("steps", count(f("steps")), &method(v));
        row(
            "wall time",
            format!("{} s", n("wall_s")),
            &format!("{} grain-steps/s", n("grain_steps_per_s")),
        );
    } else {
        let (th, tc) = (n("t_hot"), n("t_cold"));
        row(
            "Q_hot",
            n("q_hot"),
            &format!("per unit time, from the hot wall (T = {th}) in"),
        );
        row(
            "Q_cold",
            n("q_cold"),
            &format!("per unit time, out at the cold wall (T = {tc})"),
        );
        row(
            "dissipation",
            v.pointer("/rates/dis")
                .and_then(Value::as_f64)
                .map_or("–".into(), num),
            "per unit time, lost in collisions",
        );
        let window = format!(
            "t = {} … {}",
            n("warmup"),
            f("warmup")
                .zip(f("window"))
                .map_or("–".into(), |(a, b)| num(a + b))
        );
        let (bars, range) = profile(v);
        row("T profile", bars, &range);
        let (verdict, note) = steadiness(v);
        row("window", window, &verdict);
        if let Some(note) = note {
            row("", String::new(), &note);
        }
        row(
            "balance error",
            n("balance_error"),
            "(in − out − dissipated − ΔE_kin) / in",
        );
        row(
            "events/s",
            n("events_per_s"),
            &format!(
                "per wall second ({} events in {} s)",
                count(f("events")),
                n("wall_s")
            ),
        );
        row(
            "collisions",
            n("collision_rate"),
            "per unit of simulated time (window)",
        );
        if f("diluteness").is_some() {
            row(
                "t0/τ_free",
                n("diluteness"),
                &format!(
                    "contact duration t0 = {} over the measured mean free time{}",
                    n("t0"),
                    if v.get("diluteness_warning").is_some() {
                        ": TOO DENSE for the event engine (below)"
                    } else {
                        ""
                    }
                ),
            );
        }
    }
    if let Some(r) = v.get("recording") {
        let path = r.get("path").and_then(Value::as_str).unwrap_or("?");
        let ok = r.get("ok").and_then(Value::as_bool).unwrap_or(true);
        let bytes = std::fs::metadata(path).map_or(0, |m| m.len());
        row(
            "recording",
            path.to_string(),
            &format!(
                "{}{}",
                crate::record::estimate::human(bytes as f64),
                if ok { "" } else { ", FAILED (see below)" }
            ),
        );
    }
    let w0 = rows.iter().map(|r| r.0.chars().count()).max().unwrap_or(0);
    let w1 = rows
        .iter()
        .filter(|r| !["recording", "T profile", "window"].contains(&r.0.as_str()))
        .map(|r| r.1.chars().count())
        .max()
        .unwrap_or(0);
    let mut out = vec![format!("{name} · {end} at t = {t}")];
    for (a, b, c) in rows {
        let pad = w1.saturating_sub(b.chars().count());
        out.push(
            format!("  {a:<w0$}  {b}{}  {c}", " ".repeat(pad))
                .trim_end()
                .into(),
        );
    }
    if let Some(w) = v.get("diluteness_warning").and_then(Value::as_str) {
        out.push(format!("  warning: {w}"));
    }
    out.push("  (everything else: --json)".into());
    out
}

/// A count as a whole number.
fn count(x: Option<f64>) -> String {
    match x {
        Some(c) if c.fract() == 0.0 && c.abs() < 1e15 => format!("{}", c as i64),
        Some(c) => num(c),
        None => "–".into(),
    }
}

fn end_word(e: &Value) -> String {
    match e {
        Value::String(s) if s == "interrupted" => "stopped".into(),
        Value::String(s) => s.clone(),
        Value::Object(o) => o
            .iter()
            .next()
            .map_or("ended".into(), |(k, v)| match v.as_str() {
                Some(why) => format!("{k} ({why})"),
                None => k.clone(),
            }),
        _ => "ended".into(),
    }
}

fn method(v: &Value) -> String {
    match (
        v.get("method").and_then(Value::as_str),
        v.get("dt").and_then(Value::as_f64),
    ) {
        (Some(m), Some(dt)) => format!("{m}, dt = {}", num(dt)),
        (Some(m), None) => m.to_string(),
        _ => String::new(),
    }
}

/// The temperature profile on one line: T at x = 0, a bar per bin (from the minimum), T at
/// x = L; and its bins and range.
fn profile(v: &Value) -> (String, String) {
    const BARS: [char; 8] = ['▁', '▂', '▃', '▄', '▅', '▆', '▇', '█'];
    let p: Vec<f64> = v
        .get("temperature_profile")
        .and_then(Value::as_array)
        .map(|a| a.iter().filter_map(Value::as_f64).collect())
        .unwrap_or_default();
    if p.is_empty() {
        return ("–".into(), String::new());
    }
    let lo = p.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = p.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let bars: String = p
        .iter()
        .map(|&x| {
            let f = if hi > lo { (x - lo) / (hi - lo) } else { 0.5 };
            BARS[((f * 7.0).round() as usize).min(7)]
        })
        .collect();
    (
        format!("{} {bars} {}", num(p[0]), num(p[p.len() - 1])),
        format!("{} bins x=0…L, {}…{}", p.len(), num(lo), num(hi)),
    )
}

/// Fractional imbalance of the fluxes over the window, (Q_hot − Q_cold − dissipation) / Q_hot,
/// above which the window is called transient: a steady state has them balance (a long
/// gas-m-3-6 run, t_end = 20000, balances to 0.3 %; at the thesis' t_end = 2000 it is still
/// heating, 8.6 %).
pub const STEADY_TOLERANCE: f64 = 0.03;

/// Whether the window is a steady state, from the energy balance of its own rates.
fn steadiness(v: &Value) -> (String, Option<String>) {
    let f = |k: &str| v.get(k).and_then(Value::as_f64);
    let dis = v.pointer("/rates/dis").and_then(Value::as_f64);
    let (Some(hot), Some(cold), Some(dis)) = (f("q_hot"), f("q_cold"), dis) else {
        return ("after the warm-up".into(), None);
    };
    let net = hot - cold - dis;
    if hot.abs() <= 1e-12 * cold.abs().max(dis.abs()) {
        // Nothing (to rounding) enters at the hot wall: a percentage of it means nothing.
        if net == 0.0 {
            return ("no heat flows in the window".into(), None);
        }
        let how = if net > 0.0 { "heating" } else { "cooling" };
        return (
            format!("NOT steady: the gas is {how} and takes no heat from the hot wall"),
            Some(format!(
                "Q_hot − Q_cold − dissipation = {} per unit time; raise run.t_end, or see \
                 the warnings above",
                num(net)
            )),
        );
    }
    let imbalance = net / hot.abs();
    if imbalance.abs() <= STEADY_TOLERANCE {
        let pct = num(100.0 * imbalance.abs());
        return (
            format!("steady: Q_hot = Q_cold + dissipation to {pct} %"),
            None,
        );
    }
    let how = if imbalance > 0.0 {
        "heating"
    } else {
        "cooling"
    };
    (
        format!("NOT steady yet: the gas is still {how}"),
        Some(format!(
            "Q_hot − Q_cold − dissipation = {} % of Q_hot; raise run.t_end",
            num(100.0 * imbalance)
        )),
    )
}

#[cfg(test)]
mod tests {
    use super::steadiness;
    use serde_json::json;

    fn window(hot: f64, cold: f64, dis: f64) -> serde_json::Value {
        json!({"q_hot": hot, "q_cold": cold, "rates": {"dis": dis}})
    }

    #[test]
    fn a_window_without_heat_from_the_hot_wall_gets_no_percentage_of_it() {
        let (verdict, note) = steadiness(&window(0.0, 0.0, 0.6703));
        assert!(verdict.contains("cooling"), "{verdict}");
        let note = note.expect("a note");
        assert!(note.contains("-0.6703 per unit time"), "{note}");
        assert!(!note.contains('%') && !note.contains('∞'), "{note}");
        assert_eq!(
            steadiness(&window(0.0, 0.0, 0.0)).0,
            "no heat flows in the window"
        );
    }

    #[test]
    fn steady_and_unsteady_windows_are_told_apart_by_the_balance() {
        assert!(steadiness(&window(1.0, 0.5, 0.49)).0.starts_with("steady"));
        let (verdict, note) = steadiness(&window(1.0, 0.5, 0.2));
        assert!(verdict.contains("heating"), "{verdict}");
        assert!(note.unwrap().contains("30 % of Q_hot"));
    }
}
