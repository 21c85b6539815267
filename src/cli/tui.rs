//! Entry points from the command line into the TUI: the picker (bare `grainline`), a live
//! run (`grainline run SCENE` without `--headless`) and a replay (`grainline replay`).

use super::{CliResult, Failure};
use crate::run::RunEnd;
use crate::scene::Loaded;
use crate::tui::{self, App, FrameSource, Hooks, Notices, SinkFactory, Theme};
use std::io::IsTerminal;
use std::sync::OnceLock;

/// How the TUI draws: frame-rate cap and colours.
#[derive(Clone, Debug)]
pub struct TuiOptions {
    /// Frames drawn per second at most: `--fps`, else `GRAINLINE_FPS`, else 15.
    pub fps: f64,
    pub theme: Theme,
    /// A `GRAINLINE_FPS` that is not a valid rate (reported when the TUI would start).
    pub fps_error: Option<String>,
    /// How fast runs go: `--pace`, else the scene's default pace.
    pub speed: tui::Speed,
}

static FPS_FLAG: OnceLock<Option<f64>> = OnceLock::new();
static PACE_FLAG: OnceLock<Option<tui::Speed>> = OnceLock::new();

/// Bare `grainline --pace`, set once by `main` (`run --pace` is passed in directly).
pub fn set_pace_flag(pace: Option<tui::Speed>) {
    let _ = PACE_FLAG.set(pace);
}

/// `--pace`: simulated time per wall second, `max` or `auto`.
pub fn parse_pace(text: &str) -> Result<tui::Speed, String> {
    tui::speed::parse_pace(text)
}

/// The global `--fps` flag, set once by `main`.
pub fn set_fps_flag(fps: Option<f64>) {
    let _ = FPS_FLAG.set(fps);
}

/// `--fps` / `GRAINLINE_FPS`: frames per second, 0.5 to 120.
pub fn parse_fps(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(f) if (0.5..=120.0).contains(&f) => Ok(f),
        _ => Err(format!(
            "`{text}`: expected frames per second, a number from 0.5 to 120"
        )),
    }
}

impl Default for TuiOptions {
    fn default() -> Self {
        let (mut fps, mut fps_error) = (tui::DEFAULT_FPS, None);
        if let Some(Some(f)) = FPS_FLAG.get() {
            fps = *f;
        } else if let Ok(v) = std::env::var("GRAINLINE_FPS") {
            match parse_fps(&v) {
                Ok(f) => fps = f,
                Err(e) => fps_error = Some(format!("GRAINLINE_FPS={e}")),
            }
        }
        TuiOptions {
            fps,
            theme: Theme::from_env(),
            fps_error,
            speed: PACE_FLAG
                .get()
                .copied()
                .flatten()
                .unwrap_or(tui::Speed::Auto),
        }
    }
}

/// Before anything starts: a terminal to draw on and a valid frame rate.
fn need_terminal(opts: &TuiOptions) -> CliResult {
    if let Some(e) = &opts.fps_error {
        return Err(Failure::Input(anyhow::anyhow!("{e}")));
    }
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
    need_terminal(opts)?;
    let mut app = App::picker(hooks, opts.theme);
    app.speed = opts.speed;
    app.picker.add_dir(std::path::Path::new("sessions"));
    let recordings = app.hooks.recordings.clone();
    let ends = drive(app, opts)?;
    for end in &ends {
        eprintln!("{}", describe_end(end));
    }
    print_recordings(&recordings.lock().unwrap_or_else(|e| e.into_inner()));
    Ok(())
}

/// After the TUI: where every recording of the session went, its size and state (stderr).
pub fn print_recordings(recs: &[crate::record::RecordingHealth]) {
    if recs.is_empty() {
        return;
    }
    let n = recs.len();
    eprintln!(
        "{n} recording{} (one per start or restart):",
        if n == 1 { "" } else { "s" }
    );
    for h in recs {
        let state = match h.error() {
            Some(e) if e.starts_with(crate::record::RECORDING_STOPPED) => {
                "stopped early (disk nearly full), finished".to_string()
            }
            Some(_) if h.finished() => "FAILED, finished with what it holds".to_string(),
            Some(_) => "FAILED, readable up to its last chunk".to_string(),
            None if h.finished() => "finished".to_string(),
            None => "unfinished".to_string(),
        };
        eprintln!(
            "  {}  {}  {state}",
            h.path.display(),
            crate::record::estimate::human(h.bytes() as f64)
        );
    }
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
    // Whether the run slowed down as it went (the summary's `phases`, once it has all ten).
    let drift = end.summary["phases"]["last_over_first"]
        .as_f64()
        .map_or(String::new(), |r| {
            format!("; wall time per step, last tenth / first: {r:.3}")
        });
    format!(
        "run {reason} at step {} (t = {}) after {:.3} s wall: {:.4e} steps/s{drift}",
        end.index, end.t, end.wall_s, rate
    )
}

/// `grainline run SCENE` in the TUI: starts at once; `sinks` is called for the first run and
/// for every restart (one recording each). Returns how each run ended, last one last.
/// `notices` carries the factory's warnings (no viewer, …) to the footer.
pub fn live(
    loaded: Loaded,
    sinks: SinkFactory,
    notices: Notices,
    recordings: tui::Recordings,
    opts: &TuiOptions,
) -> Result<Vec<RunEnd>, Failure> {
    need_terminal(opts)?;
    let hooks = Hooks {
        sinks,
        notices,
        recordings,
        ..Hooks::default()
    };
    let app = App::live(loaded, hooks, opts.theme, opts.speed)
        .map_err(|e| Failure::Input(anyhow::anyhow!("{e}")))?;
    drive(app, opts)
}

/// `grainline replay FILE.mcap`: plays a recording opened by the reader.
pub fn replay(source: Box<dyn FrameSource>, opts: &TuiOptions) -> CliResult {
    need_terminal(opts)?;
    let app = App::replay(source, Hooks::default(), opts.theme)
        .map_err(|e| Failure::Input(anyhow::anyhow!("{e}")))?;
    drive(app, opts).map(|_| ())
}
