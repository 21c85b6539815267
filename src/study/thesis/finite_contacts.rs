//! Beyond the thesis: its gas figures whose claims depend on the collisions being instantaneous
//! (the flux vs ΔT threshold of Fig 3.3, the profiles of Figs 3.4-3.5, flux vs L of Figs
//! 3.6-3.9), run again with the soft engine, whose contacts last the thesis' own t0 = π/√2
//! (its unit-stiffness contact, `gas.t0` unset), at the same scale, seeds and windows. Each
//! claim is judged with the same criterion as the instantaneous run; a claim survives finite
//! contacts when the soft engine's numbers pass it too. Files go to `finite-t0/`.

use super::common::{Model, Status, Verdict, drive, mean_se, num, par_map};
use super::{Scale, gas_delta, gas_length, gas_profiles};
use std::fmt::Write as _;
use std::path::Path;

/// Sub-folder of the results with this section's figures.
pub const DIR: &str = "finite-t0";
/// Soft steps per contact duration (the diluteness study's resolution).
pub const STEPS_PER_CONTACT: f64 = 20.0;
/// Names of the groups of `thesis::run` whose verdicts belong to this section.
pub const GROUP_DELTA: &str = "finite contacts: ΔT ensemble, soft engine (Figs 3.3-3.5)";
pub const GROUP_LENGTH: &str = "finite contacts: lengths, soft engine (Figs 3.6-3.9)";

pub fn is_group(name: &str) -> bool {
    name == GROUP_DELTA || name == GROUP_LENGTH
}

/// The contact duration the soft runs use (both models: π/√(2 − γ²) and 2π/√(8 − γ²) agree
/// to O(γ²), 1e-7 relative at γ = 5e-4).
pub fn t0(scale: &Scale) -> f64 {
    Model::M.t0(scale.gamma)
}

fn sets(scale: &Scale, steps: f64) -> Vec<String> {
    vec![
        "integrator.method=soft".into(),
        format!("integrator.dt={:?}", t0(scale) / steps),
    ]
}

/// Q_cold at the largest ΔT per model, at the section's step and at half of it, (mean, se)
/// each: the integrator's share of what the soft runs show. One sentence per model.
fn integrator_check(
    scale: &Scale,
    points: &[gas_delta::Point],
) -> Result<Vec<(Model, String)>, String> {
    let dt_max = scale.delta_t.iter().copied().fold(0.0, f64::max);
    let t_hot = gas_delta::T_COLD + dt_max;
    let tasks: Vec<(Model, u64)> = gas_delta::MODELS
        .iter()
        .flat_map(|&m| (1..=scale.seeds).map(move |s| (m, s)))
        .collect();
    let half = sets(scale, 2.0 * STEPS_PER_CONTACT);
    let runs = par_map(&tasks, |&(m, seed)| {
        drive(
            &gas_delta::spec(scale, m, t_hot, seed).scene_with(&half)?,
            None,
        )
        .map(|d| d.summary)
    });
    let mut words = Vec::new();
    for model in gas_delta::MODELS {
        let q: Vec<f64> = tasks
            .iter()
            .zip(&runs)
            .filter(|((m, _), _)| *m == model)
            .map(|(_, r)| r.as_ref().map(|v| num(v, "q_cold")).map_err(Clone::clone))
            .collect::<Result<_, String>>()?;
        let (h, hse) = mean_se(&q);
        let (a, ase) = points
            .iter()
            .find(|p| p.model == model && (p.t_hot - t_hot).abs() < 1e-12)
            .map_or((f64::NAN, f64::NAN), |p| p.stat("q_cold"));
        words.push((
            model,
            format!(
                "; integrator check, Q_cold at ΔT = {dt_max}: {a:.4} ± {ase:.4} at step \
                 t0/{STEPS_PER_CONTACT}, {h:.4} ± {hse:.4} at t0/{}",
                2.0 * STEPS_PER_CONTACT
            ),
        ));
    }
    Ok(words)
}

fn out_dir(dir: &Path) -> Result<std::path::PathBuf, String> {
    let sub = dir.join(DIR);
    std::fs::create_dir_all(&sub).map_err(|e| format!("{}: {e}", sub.display()))?;
    Ok(sub)
}

/// The verdicts of a sub-folder run, their files named from the results folder.
fn relocate(v: Vec<Verdict>, note: &str) -> Vec<Verdict> {
    v.into_iter()
        .map(|mut v| {
            v.files = v.files.iter().map(|f| format!("{DIR}/{f}")).collect();
            v.measured.push_str(note);
            v
        })
        .collect()
}

/// Figs 3.3-3.5 with finite contacts: the ΔT ensemble on the soft engine.
pub fn delta(scale: &Scale, dir: &Path) -> Result<Vec<Verdict>, String> {
    let sub = out_dir(dir)?;
    let points = gas_delta::ensemble_with(scale, &sets(scale, STEPS_PER_CONTACT))?;
    let ratios: Vec<f64> = points
        .iter()
        .map(|p| p.stat("diluteness").0)
        .filter(|r| r.is_finite())
        .collect();
    let (lo, hi) = ratios
        .iter()
        .fold((f64::INFINITY, 0.0f64), |a, &r| (a.0.min(r), a.1.max(r)));
    let note = format!(
        " [soft engine, t0 = {:.3}: t0/τ_free {lo:.2}–{hi:.2}]",
        t0(scale)
    );
    let check = integrator_check(scale, &points)?;
    let mut v = gas_delta::fig_3_3(scale, &points, &sub)?;
    for v in v.iter_mut() {
        for (m, words) in &check {
            if v.claim.starts_with(&format!("model {}:", m.name())) {
                v.measured.push_str(words);
            }
        }
    }
    v.extend(gas_profiles::fig_3_4_5(scale, &points, &sub)?);
    Ok(relocate(v, &note))
}

/// Figs 3.6-3.9 with finite contacts: the length series on the soft engine.
pub fn lengths(scale: &Scale, dir: &Path) -> Result<Vec<Verdict>, String> {
    let sub = out_dir(dir)?;
    let v = gas_length::run_with(scale, &sub, &sets(scale, STEPS_PER_CONTACT))?;
    Ok(relocate(
        v,
        &format!(" [soft engine, t0 = {:.3}]", t0(scale)),
    ))
}

/// Does the thesis' claim survive finite contacts? Judged on the soft engine's status alone.
pub fn survives(s: Status) -> &'static str {
    match s {
        Status::Reproduced => "survives",
        Status::Partly => "partly survives",
        Status::NotReproduced => "does not survive",
        Status::NotRun => "not run",
    }
}

fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// The section's markdown: one row per claim, the instantaneous run's verdict beside the
/// soft run's numbers and whether the claim survives.
pub fn section(scale: &Scale, event: &[Verdict], finite: &[Verdict], wall_s: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "\n## Beyond the thesis: its gas figures with finite contacts\n\n\
         The event-driven runs above replace each contact by its instantaneous map, which \
         holds only while t0/τ_free ≪ 1 (README, \"How dilute the gas must be\"): the thesis' \
         own scenes sit at t0/τ_free ≈ 3–5. Here the claims that depend on it are judged again \
         with the soft engine, whose contacts last the thesis' t0 = {:.4} (its unit-stiffness \
         harmonic contact with the same γ), step t0/{} , on the same scenes, seeds and \
         windows, with the same criteria. A claim **survives** finite contacts when the soft \
         runs pass its criterion. Files in `{DIR}/`; wall time of this section {wall_s:.1} s.\n",
        t0(scale),
        STEPS_PER_CONTACT
    );
    let count = |st: Status| finite.iter().filter(|v| v.status == st).count();
    let _ = writeln!(
        s,
        "**Summary:** {} survive, {} partly, {} do not survive (of {} claims).\n",
        count(Status::Reproduced),
        count(Status::Partly),
        count(Status::NotReproduced),
        finite.len()
    );
    let _ = writeln!(
        s,
        "| Fig. | Thesis says | Instantaneous collisions (above) | Contacts lasting t0: measured | Claim |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|");
    for v in finite {
        let ev = event
            .iter()
            .find(|e| e.figure == v.figure && e.claim == v.claim)
            .map_or("—", |e| e.status.as_str());
        let _ = writeln!(
            s,
            "| {} | {} | {ev} | {} | **{}** |",
            cell(
                v.figure
                    .trim_start_matches("Figs ")
                    .trim_start_matches("Fig ")
            ),
            cell(&v.claim),
            cell(&v.measured),
            survives(v.status)
        );
    }
    s
}

/// (model, ΔT, Q_cold, se) rows of a Fig 3.3 CSV.
pub fn q_cold_rows(path: &Path) -> Vec<(String, f64, f64, f64)> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Vec::new();
    };
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name);
    let (Some(m), Some(d), Some(q), Some(e)) = (
        col("model"),
        col("delta_t"),
        col("q_cold"),
        col("q_cold_se"),
    ) else {
        return Vec::new();
    };
    lines
        .filter_map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            let x = |i: usize| c.get(i)?.parse::<f64>().ok();
            Some((c.get(m)?.to_string(), x(d)?, x(q)?, x(e)?))
        })
        .collect()
}

/// Heat reaching the cold wall at the largest ΔT, instantaneous against finite contacts.
fn headline(dir: &Path) -> String {
    let ev = q_cold_rows(&dir.join("fig3_3_net_transport.csv"));
    let soft = q_cold_rows(&dir.join(DIR).join("fig3_3_net_transport.csv"));
    let mut words = Vec::new();
    for model in ["M", "D"] {
        let last = |rows: &[(String, f64, f64, f64)]| {
            rows.iter()
                .filter(|r| r.0 == model)
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .cloned()
        };
        if let (Some(e), Some(s)) = (last(&ev), last(&soft)) {
            words.push(format!(
                "model {model} {:.3} ± {:.3} with instantaneous collisions, {:.3} ± {:.3} with \
                 contacts lasting t0 (× {:.3})",
                e.2,
                e.3,
                s.2,
                s.3,
                s.2 / e.2
            ));
        }
        let dt = last(&ev).map_or(f64::NAN, |e| e.1);
        if model == "M" && !words.is_empty() {
            words[0] = format!("at ΔT = {dt}: {}", words[0]);
        }
    }
    if words.is_empty() {
        return String::new();
    }
    format!(
        "**Heat reaching the cold wall** (Fig 3.3's Q_cold) {}.\n",
        words.join("; ")
    )
}

/// Append the section to REPORT.md and write its verdicts as `finite-t0/verdicts.json`.
pub fn append(
    dir: &Path,
    scale: &Scale,
    event: &[Verdict],
    finite: &[Verdict],
    wall_s: f64,
) -> Result<(), String> {
    if finite.is_empty() {
        return Ok(());
    }
    let path = dir.join("REPORT.md");
    let mut text =
        std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    text.push_str(&section(scale, event, finite, wall_s));
    let h = headline(dir);
    if !h.is_empty() {
        text.push('\n');
        text.push_str(&h);
    }
    std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "t0": t0(scale),
        "steps_per_contact": STEPS_PER_CONTACT,
        "verdicts": finite,
    }))
    .expect("verdicts serialise");
    let p = dir.join(DIR).join("verdicts.json");
    std::fs::write(&p, json).map_err(|e| format!("{}: {e}", p.display()))
}
