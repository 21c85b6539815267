//! `grainline wave`: the exact discrete solitary wave of the chain (PHYSICS.md §4) for a given
//! amplitude or speed — speed, energy, momentum, the refinement study, and the strain and
//! velocity profiles as CSV.

use super::{CliResult, Failure};
use crate::physics::wave;
use std::io::Write;

#[derive(Debug, clap::Args)]
#[command(
    allow_negative_numbers = true,
    after_help = "Examples:\n  grainline wave --b 1e-5 --amplitude 0.5\n  grainline wave --b 4 --delta 0.2 --speed 1.3 --json\n  grainline wave --b 0 --amplitude 1 --profile hertz.csv"
)]
pub struct WaveArgs {
    /// B̃, the weight of the d^6 term (≥ 0).
    #[arg(long)]
    pub b: f64,
    /// Far-field precompression δ (≥ 0; default 0, sonic vacuum).
    #[arg(long, default_value_t = 0.0)]
    pub delta: f64,
    /// Amplitude A = max strain − δ (> 0).
    #[arg(long, conflicts_with = "speed", required_unless_present = "speed")]
    pub amplitude: Option<f64>,
    /// Speed c in grains per unit time (> √F'(δ)).
    #[arg(long)]
    pub speed: Option<f64>,
    /// One JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Write ξ, strain r(ξ), grain velocity V(ξ) on the base grid to this CSV file.
    #[arg(long, value_name = "FILE.csv")]
    pub profile: Option<std::path::PathBuf>,
}

fn input(e: impl std::fmt::Display) -> Failure {
    Failure::Input(anyhow::anyhow!("{e}"))
}

pub fn main(a: &WaveArgs) -> CliResult {
    let start = std::time::Instant::now();
    let amp = match (a.amplitude, a.speed) {
        (Some(x), _) => x,
        (None, Some(c)) => wave::amplitude_for_speed(a.b, a.delta, c).map_err(input)?,
        (None, None) => unreachable!("clap requires one"),
    };
    let w = wave::with_amplitude(a.b, a.delta, amp).map_err(input)?;
    let wall_ms = start.elapsed().as_secs_f64() * 1e3;
    if let Some(path) = &a.profile {
        write_profile(path, &w)
            .map_err(|e| Failure::Input(anyhow::anyhow!("--profile {}: {e}", path.display())))?;
    }
    if a.json {
        let mut v = serde_json::to_value(&w).expect("json");
        v["wall_ms"] = serde_json::json!(wall_ms);
        v["target_speed"] = serde_json::json!(a.speed);
        v["grid_points"] = serde_json::json!(w.strain.len());
        v["h"] = serde_json::json!(w.h);
        v["xi0"] = serde_json::json!(w.xi0);
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
        return Ok(());
    }
    println!(
        "exact solitary wave: B̃ = {}, δ = {}, A = {}",
        a.b, a.delta, w.amplitude
    );
    println!("  speed c          {} grains per unit time", sig(w.speed));
    if a.delta > 0.0 {
        println!(
            "  sound speed c0   {}   (c/c0 − 1 = {:.6e})",
            sig(w.sound_speed),
            w.speed / w.sound_speed - 1.0
        );
    }
    println!("  energy           {}", sig(w.energy));
    println!("  momentum         {}", sig(w.momentum));
    println!("  max velocity     {}", sig(w.max_velocity));
    println!("  refinement       (box L grains, m points a grain → c)");
    for lv in &w.refinement {
        println!(
            "    L = {:>6}, m = {:>3}: c = {}  ({} iterations)",
            lv.length,
            lv.per_grain,
            sig(lv.speed),
            lv.iterations
        );
    }
    println!(
        "  spread {:.1e}, residual {:.1e}, tail {:.1e}, momentum identity {:.1e}; {:.1} ms",
        w.refinement_spread, w.residual, w.tail, w.momentum_identity, wall_ms
    );
    Ok(())
}

/// 15 significant digits, plain where the number is of moderate size.
fn sig(x: f64) -> String {
    let mag = if x == 0.0 {
        0.0
    } else {
        x.abs().log10().floor()
    };
    if (-4.0..15.0).contains(&mag) {
        format!("{:.*}", (14.0 - mag) as usize, x)
    } else {
        format!("{x:.14e}")
    }
}

fn write_profile(path: &std::path::Path, w: &wave::Wave) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(f, "xi,strain,velocity")?;
    for (i, (r, v)) in w.strain.iter().zip(&w.velocity).enumerate() {
        writeln!(f, "{:.17e},{:.17e},{:.17e}", w.xi0 + i as f64 * w.h, r, v)?;
    }
    f.flush()
}
