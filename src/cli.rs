//! Command-line flags (clap) → validated configuration. Raw flags live here; each
//! subcommand's behaviour lives in its own file under `cli/`.

pub mod accuracy;
pub mod accuracy_dilute;
pub mod bca;
pub mod bca_damped;
pub mod export;
pub mod inspect;
pub mod mcap_source;
pub mod progress;
pub mod recover;
pub mod replay;
pub mod reproduce;
pub mod rerun_args;
pub mod run;
pub mod scenes;
pub mod signals;
pub mod summary;
pub mod sweep;
pub mod tui;
pub mod tui_default;
pub mod verify;
pub mod wave;

use clap::{Parser, Subcommand};

/// grainline — a terminal workbench for one-dimensional granular transport.
///
/// Simulates a mechanical pulse in a chain of O-rings (sonic vacuum, constant precompression,
/// or a vertical column under gravity) against the binary collision approximation, and heat
/// flowing through a viscous granular gas between two thermal walls. Runs are chosen and
/// steered in a terminal UI, or run headless with JSON output for scripts.
///
/// With no subcommand, opens the TUI on the scene picker.
#[derive(Debug, Parser)]
#[command(name = "grainline", version, about, long_about, after_help = EXIT_CODES)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// The TUI draws at most this many frames per second (default 15; 0.5 to 120). Also
    /// `GRAINLINE_FPS`; the flag wins.
    #[arg(long, value_name = "FPS", value_parser = tui::parse_fps)]
    pub fps: Option<f64>,
    /// The TUI paces runs at this much simulated time per wall second (default: the scene's
    /// t_end / 30, so a run lasts about 30 s); `max` = as fast as possible. Also `run --pace`.
    #[arg(long, value_name = "PACE", value_parser = tui::parse_pace)]
    pub pace: Option<crate::tui::Speed>,
}

pub const EXIT_CODES: &str = "Exit codes: 0 success, 1 a failed check (verify mismatch, instability, a recording that could not be written), 2 bad input.";

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scene: a file path or a built-in preset name (see `grainline scenes`).
    Run(run::RunArgs),
    /// List the preset scenes (built into the binary and in sessions/), or every scene key.
    Scenes(scenes::ScenesArgs),
    /// The binary collision approximation alone: pulse speed, residence time, z_max (no simulation).
    Bca(bca::BcaArgs),
    /// The exact discrete solitary wave: speed, energy, momentum, profiles (PHYSICS.md §4).
    Wave(wave::WaveArgs),
    /// What accuracy costs in time: error vs wall time per method and step.
    Accuracy(accuracy::AccuracyArgs),
    /// Parameter sweeps and seed ensembles on all cores (resumable; SLURM job arrays).
    Sweep(sweep::SweepArgs),
    /// Convert an MCAP recording into a Rerun `.rrd` file (same layout as `run --rerun`).
    Export(export::ExportArgs),
    /// What a recording holds: scene, seed, channels, counts, keyframes, finished or not.
    Inspect(inspect::InspectArgs),
    /// Re-simulate a recording and compare every frame bit for bit (exit 1 on a mismatch).
    Verify(verify::VerifyArgs),
    /// A clean, finished copy of everything a damaged, cut or killed recording still holds.
    Recover(recover::RecoverArgs),
    /// Play a recording back (TUI), or `--headless --at STEP` to print the state at a step.
    Replay(replay::ReplayArgs),
    /// Every figure of the thesis' results chapter (SVG + CSV) and REPORT.md with verdicts.
    Reproduce(reproduce::ReproduceArgs),
}

/// The failure classes the process exits with.
#[derive(Debug)]
pub enum Failure {
    /// Bad input: exit 2.
    Input(anyhow::Error),
    /// A check failed (verification mismatch, instability): exit 1.
    Check(anyhow::Error),
}

impl Failure {
    pub fn code(&self) -> i32 {
        match self {
            Failure::Input(_) => 2,
            Failure::Check(_) => 1,
        }
    }
}

impl<E: Into<anyhow::Error>> From<E> for Failure {
    fn from(e: E) -> Self {
        Failure::Input(e.into())
    }
}

pub type CliResult = Result<(), Failure>;

/// An error and its causes in one line, each cause once: errors that already print their
/// source (`cannot read F: No such file…`) are not followed by it again.
pub fn error_text(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let c = cause.to_string();
        if !text.contains(&c) {
            if !text.is_empty() {
                text.push_str(": ");
            }
            text.push_str(&c);
        }
    }
    text
}
