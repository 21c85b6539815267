//! Entry points from the command line into the TUI: the picker (bare `grainline`), a live
//! run (`grainline run SCENE` without `--headless`) and a replay (`grainline replay`).

use super::{CliResult, Failure};
use crate::run::RunEnd;
use crate::scene::Loaded;
use crate::tui::{self, App, FrameSource, Hooks, SinkFactory, Theme};
use std::io::IsTerminal;

/// How the TUI draws: frame-rate cap and colours.
#[derive(Clone, Copy, Debug)]
pub struct TuiOptions {
    /// Frames drawn per second at most (default 15; `GRAINLINE_FPS` overrides the default).
    pub fps: f64,
    pub theme: Theme,
}

impl Default for TuiOptions {
    fn default() -> Self {
        let fps = std::env::var("GRAINLINE_FPS")
            .ok()
            .and_then(|v| v.parse().ok())
            .filter(|f: &f64| *f > 0.0);
        TuiOptions {
            fps: fps.unwrap_or(tui::DEFAULT_FPS),
            theme: Theme::from_env(),
        }
    }
}

fn need_terminal() -> CliResult {
    if std::io::stdout().is_terminal() && std::io::stdin().is_terminal() {
        Ok(())
    } else {
        Err(Failure::Input(anyhow::anyhow!(
            "the TUI needs a terminal; use `grainline run SCENE --headless` (or `grainline scenes`) in scripts"
        )))
    }
}

fn drive(app: App, opts: &TuiOptions) -> Result<Vec<RunEnd>, Failure> {
    let app = tui::term::run(app, opts.fps)
        .map_err(|e| Failure::Input(anyhow::anyhow!("terminal error: {e}")))?;
    Ok(app.ends)
}

/// Bare `grainline`: the scene picker. `hooks.sinks` makes each run's recording.
pub fn picker(opts: &TuiOptions, hooks: Hooks) -> CliResult {
    need_terminal()?;
    let ends = drive(App::picker(hooks, opts.theme), opts)?;
    for end in &ends {
        eprintln!("{}", describe_end(end));
    }
    Ok(())
}

/// One line per finished run, printed after the terminal is restored (scripts read it).
pub fn describe_end(end: &RunEnd) -> String {
    let reason = match &end.reason {
        crate::run::EndReason::Finished => "finished".to_string(),
        crate::run::EndReason::Interrupted => "stopped".to_string(),
        crate::run::EndReason::Unstable(why) => format!("unstable: {why}"),
    };
    let rate = if end.wall_s > 0.0 {
        end.index as f64 / end.wall_s
    } else {
        0.0
    };
    format!(
        "run {reason} at step {} (t = {}) after {:.3} s wall: {:.4e} steps/s",
        end.index, end.t, end.wall_s, rate
    )
}

/// `grainline run SCENE` in the TUI: starts at once; `sinks` is called for the first run and
/// for every restart (one recording each). Returns how each run ended, last one last.
pub fn live(loaded: Loaded, sinks: SinkFactory, opts: &TuiOptions) -> Result<Vec<RunEnd>, Failure> {
    need_terminal()?;
    let hooks = Hooks {
        sinks,
        ..Hooks::default()
    };
    let app =
        App::live(loaded, hooks, opts.theme).map_err(|e| Failure::Input(anyhow::anyhow!("{e}")))?;
    drive(app, opts)
}

/// `grainline replay FILE.mcap`: plays a recording opened by the reader.
pub fn replay(source: Box<dyn FrameSource>, opts: &TuiOptions) -> CliResult {
    need_terminal()?;
    let app = App::replay(source, Hooks::default(), opts.theme)
        .map_err(|e| Failure::Input(anyhow::anyhow!("{e}")))?;
    drive(app, opts).map(|_| ())
}
