//! `grainline replay FILE.mcap`: the TUI playback, or `--headless --at STEP` to print the
//! state reconstructed at a step (nearest keyframe + re-simulation).

use super::{CliResult, Failure};
use crate::record::Recording;
use crate::replay::{self, Engines, ReplayError};
use serde_json::json;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct ReplayArgs {
    /// A recording written by `grainline run`.
    pub file: PathBuf,
    /// No TUI: print the state at `--at` and exit.
    #[arg(long)]
    pub headless: bool,
    /// One JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// The step (gas: event) to reconstruct, or `t=TIME` for the first frame at or after a
    /// simulated time (default: the last step recorded).
    #[arg(long, value_name = "STEP|t=TIME")]
    pub at: Option<String>,
    /// The TUI draws at most this many frames per second (default 15; 0.5 to 120). Also
    /// `GRAINLINE_FPS`; the flag wins.
    #[arg(long, value_name = "FPS", value_parser = super::tui::parse_fps)]
    pub fps: Option<f64>,
}

pub fn main(args: &ReplayArgs) -> CliResult {
    let terminal = {
        use std::io::IsTerminal;
        std::io::stdout().is_terminal() && std::io::stdin().is_terminal()
    };
    if !args.headless && !terminal {
        return Err(Failure::Input(anyhow::anyhow!(
            "the replay TUI needs a terminal; without one: `grainline replay {} --headless{}` prints the state there",
            args.file.display(),
            match &args.at {
                Some(a) => format!(" --at {a}"),
                None => " --at STEP".into(),
            }
        )));
    }
    if !args.headless {
        // Every frame is decoded before the TUI opens: say why a large file takes a moment.
        eprintln!("reading {}…", args.file.display());
        let source = super::mcap_source::McapSource::open(&args.file)
            .map_err(|e| Failure::Input(anyhow::anyhow!("{}: {e}", args.file.display())))?;
        return super::tui::replay(Box::new(source), &super::tui::TuiOptions::default());
    }
    let rec = Recording::open(&args.file).map_err(|e| Failure::Input(e.into()))?;
    super::inspect::warn_damage(&rec);
    let input = |e: ReplayError| Failure::Input(e.into());
    let last = replay::seek::last_step(&rec);
    let step = match args
        .at
        .as_deref()
        .map(replay::seek::parse_target)
        .transpose()
    {
        Err(e) => return Err(Failure::Input(anyhow::anyhow!("--at {e}"))),
        Ok(None) => last,
        Ok(Some(replay::seek::Target::Step(k))) => k,
        Ok(Some(replay::seek::Target::Time(t))) => first_at(&rec, t)?,
    };
    if step > last {
        return Err(Failure::Input(anyhow::anyhow!(
            "--at {step}: the recording holds steps 0..={last}"
        )));
    }
    // Reach step - 1, then take one step, so the re-simulated frame can be compared.
    let (sim, frame) = if step == 0 {
        (replay::seek_with(&rec, &Engines, 0).map_err(input)?, None)
    } else {
        let mut sim = replay::seek_with(&rec, &Engines, step - 1).map_err(input)?;
        let frame = sim.step();
        for s in replay::steers_after(&rec, step - 1, u64::MAX)
            .into_iter()
            .filter(|s| s.index == step)
        {
            sim.steer(&s.change)
                .map_err(|e| Failure::Input(anyhow::anyhow!("steer at step {step}: {e}")))?;
        }
        (sim, Some(frame))
    };
    let recorded = rec
        .frames_from(step)
        .next()
        .transpose()
        .map_err(|e| Failure::Input(e.into()))?
        .filter(|f| f.index() == step);
    let matches = match (&recorded, &frame) {
        (Some(r), Some(f)) => Some(replay::verify::compare(r, f).is_none()),
        _ => None,
    };
    let snap = sim.snapshot();
    let live: serde_json::Map<String, serde_json::Value> = sim
        .live()
        .into_iter()
        .map(|(k, v)| (k.to_string(), v.into()))
        .collect();
    let v = json!({
        "step": sim.index(),
        "t": sim.time(),
        "from_keyframe": rec.keyframe_before(step.saturating_sub(1)).map(|k| k.index),
        "frame": frame,
        "recorded_frame": recorded,
        "matches_recording": matches,
        "snapshot": snap,
        "live": live,
        "summary": sim.summary(),
    });
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&v).expect("json values serialise")
        );
    } else {
        println!(
            "step {} t = {}: {} grains",
            sim.index(),
            sim.time(),
            snap.positions.len()
        );
        // The TUI's formatting (~4 significant digits), so both print the same digits.
        for (k, val) in &live {
            let x = val.as_f64().unwrap_or(f64::NAN);
            let text = crate::tui::series::num(x);
            if k == "pulse_grain" {
                println!(
                    "  {k:<16} {text} (0-based: grain {} counting from 1, as the TUI)",
                    crate::tui::series::num(x + 1.0)
                );
            } else {
                println!("  {k:<16} {text}");
            }
        }
        if let Some(m) = matches {
            println!("  matches the recording: {m}");
        }
    }
    match matches {
        Some(false) => Err(Failure::Check(anyhow::anyhow!(
            "the re-simulated frame at step {step} differs from the recording"
        ))),
        _ => Ok(()),
    }
}

/// The index of the first recorded frame at or after simulated time `t`.
fn first_at(rec: &Recording, t: f64) -> Result<u64, Failure> {
    let mut last_t = None;
    for f in rec.frames() {
        let f = f.map_err(|e| Failure::Input(e.into()))?;
        if f.time() >= t {
            return Ok(f.index());
        }
        last_t = Some(f.time());
    }
    Err(Failure::Input(anyhow::anyhow!(
        "--at t={t}: {}",
        match last_t {
            Some(l) => format!("the last recorded frame is at t = {l}"),
            None => "the recording holds no frames".into(),
        }
    )))
}
