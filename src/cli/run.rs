//! `grainline run SCENE`: resolve the scene, then run it headless (progress on stderr, one
//! JSON object on stdout) or in the TUI; Ctrl-C and SIGTERM stop it at a step boundary.

use super::progress::Progress;
use super::{CliResult, Failure};
use crate::record::{RecordingHealth, Target};
use crate::run::{self, Controller, EndReason, RunEnd, RunMeta, Status};
use crate::scene::{self, Scene};
use std::io::IsTerminal;
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};
use std::time::Duration;

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Scene file (TOML) or preset name (`grainline scenes` lists them; `chain`, `gas` = defaults).
    pub scene: String,
    /// Override a scene key, e.g. `--set chain.grains=2000`, `--set effects.gravity.g=1e-3`
    /// (switches that effect on), `--set effects.gravity=off`. Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Print the fully resolved scene (every default filled in) and exit.
    #[arg(long)]
    pub dry_run: bool,
    /// Run even when the estimate is beyond 1e12 steps or events (same as
    /// `--set run.allow_long=true`; without it such a run is refused with the estimate).
    #[arg(long)]
    pub allow_long: bool,
    /// Run without the TUI (implied when stdout is not a terminal).
    #[arg(long)]
    pub headless: bool,
    /// One JSON object on stdout (progress stays on stderr).
    #[arg(long)]
    pub json: bool,
    /// Record every step to this MCAP file, which must not exist (default: a new
    /// sessions/runs/<scene>-<time>[-n].mcap).
    #[arg(long, value_name = "FILE.mcap", conflicts_with = "no_record")]
    pub record: Option<std::path::PathBuf>,
    /// With --record: replace an earlier recording at FILE (only a recording; it is
    /// replaced once the new run has started).
    #[arg(long, requires = "record")]
    pub force: bool,
    /// Do not record.
    #[arg(long)]
    pub no_record: bool,
    /// Record one frame every K steps (gas: events) instead of every one; keyframes, steers
    /// and the end are kept. Same as `--set record.every=K`; the recording says K, and
    /// `verify` checks the frames that are there.
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u64).range(1..))]
    pub log_every: Option<u64>,
    /// In the TUI: simulated time per wall second (default: t_end / 30, so a run lasts about
    /// 30 s); `max` = as fast as possible. Headless runs always go as fast as possible.
    #[arg(long, value_name = "PACE", value_parser = super::tui::parse_pace)]
    pub pace: Option<crate::tui::Speed>,
    /// The TUI draws at most this many frames per second (default 15; 0.5 to 120). Also
    /// `GRAINLINE_FPS`; the flag wins.
    #[arg(long, value_name = "FPS", value_parser = super::tui::parse_fps)]
    pub fps: Option<f64>,
    #[command(flatten)]
    pub rerun: super::rerun_args::RerunArgs,
}

pub fn main(args: &RunArgs) -> CliResult {
    let mut sets = args.sets.clone();
    if let Some(k) = args.log_every {
        sets.push(format!("record.every={k}"));
    }
    if args.allow_long {
        sets.push("run.allow_long=true".into());
    }
    let loaded = scene::load(&args.scene, &sets).map_err(|e| Failure::Input(e.into()))?;
    for w in &loaded.warnings {
        eprintln!("warning: {w}");
    }
    if args.dry_run {
        print_resolved(&loaded.scene, args.json);
        return Ok(());
    }
    let interactive = !args.headless
        && !args.json
        && std::io::stdout().is_terminal()
        && std::io::stdin().is_terminal();
    // Bad --rerun flags are input errors before anything starts, TUI or not.
    args.rerun.target().map_err(|e| Failure::Input(e.into()))?;
    let target = Target {
        path: args.record.clone(),
        force: args.force,
        scene_file: Some(std::path::PathBuf::from(&args.scene)).filter(|p| p.is_file()),
    };
    if interactive {
        let notices = crate::tui::Notices::default();
        let healths = Healths::default();
        let sinks = super::rerun_args::with_stream(
            recording_factory(target, args.no_record, healths.clone(), notices.clone()),
            args.rerun.clone(),
            notices.clone(),
        );
        let mut opts = super::tui::TuiOptions::default();
        opts.speed = args.pace.unwrap_or(opts.speed);
        let name = loaded.scene.name.clone();
        let ends = super::tui::live(loaded, sinks, notices, healths.clone(), &opts)?;
        let healths = healths.lock().expect("healths lock").clone();
        super::tui::print_recordings(&healths);
        return match ends.last() {
            Some(end) => report(end, false, healths.last(), &name).and(recordings_failed(&healths)),
            None => recordings_failed(&healths),
        };
    }
    let sim = run::engines::build(&loaded.scene).map_err(|e| Failure::Input(e.into()))?;
    let meta = meta_for(&loaded.scene);
    let mut ctl = Controller::new(sim, meta.clone());
    let health = if args.no_record {
        None
    } else {
        let sink = crate::record::sink_for(&target, &meta).map_err(|e| Failure::Input(e.into()))?;
        if let Some(w) = crate::record::estimate::space_warning(&loaded.scene, sink.path()) {
            eprintln!("warning: {w}");
        }
        let health = sink.health();
        ctl.add_sink(Box::new(sink), run::SinkRole::Recording);
        Some(health)
    };
    let warn = &mut |w: String| eprintln!("warning: {w}");
    if let Some(sink) = super::rerun_args::sink_for(&args.rerun, &meta, 0, warn)
        .map_err(|e| Failure::Input(e.into()))?
    {
        ctl.add_sink(sink, run::SinkRole::Stream);
    }
    install_signals(&ctl.stop)?;
    let end = headless(ctl, &loaded.scene, health.as_ref())?;
    if let Some(h) = &health {
        eprintln!("recording: {}", h.path.display());
    }
    report(&end, args.json, health.as_ref(), &loaded.scene.name)
}

/// The recordings of the runs started from one TUI, for the exit status.
pub type Healths = Arc<Mutex<Vec<RecordingHealth>>>;

/// Recording sinks for runs started from the TUI: one MCAP file per run (the first run uses
/// `first`, i.e. `--record FILE [--force]`; restarts get new default paths), each noted in
/// `healths`; a recording that may not fit its disk leaves a warning in `notices`.
pub fn recording_factory(
    first: Target,
    off: bool,
    healths: Healths,
    notices: crate::tui::Notices,
) -> crate::tui::SinkFactory {
    let mut next = first;
    Box::new(move |loaded: &scene::Loaded| {
        if off {
            return Ok(Vec::new());
        }
        let meta = meta_for(&loaded.scene);
        let restart = Target {
            scene_file: next.scene_file.clone(),
            ..Target::default()
        };
        let target = std::mem::replace(&mut next, restart);
        let sink = crate::record::sink_for(&target, &meta).map_err(|e| e.to_string())?;
        if let Some(w) = crate::record::estimate::space_warning(&loaded.scene, sink.path()) {
            notices.lock().unwrap_or_else(|e| e.into_inner()).push(w);
        }
        healths.lock().expect("healths lock").push(sink.health());
        Ok(vec![(
            Box::new(sink) as Box<dyn run::Sink>,
            run::SinkRole::Recording,
        )])
    })
}

/// Exit 1 if any recording of the TUI's runs failed (each said on stderr).
fn recordings_failed(healths: &[RecordingHealth]) -> CliResult {
    let failed: Vec<String> = healths.iter().filter_map(|h| h.error()).collect();
    match failed.as_slice() {
        [] => Ok(()),
        [one] => Err(Failure::Check(anyhow::anyhow!("{one}"))),
        [first, ..] => Err(Failure::Check(anyhow::anyhow!(
            "{} recordings failed; the first: {first}",
            failed.len()
        ))),
    }
}

/// What every recording of this scene carries.
pub fn meta_for(scene: &Scene) -> RunMeta {
    RunMeta::for_scene(scene)
}

/// Ctrl-C and SIGTERM set the stop flag (the run then finishes its files); a second one
/// while stopping exits at once; the process ends with 130 / 143 (`signals`).
pub fn install_signals(stop: &Arc<AtomicBool>) -> Result<(), Failure> {
    super::signals::install(stop)
        .map_err(|e| Failure::Input(anyhow::anyhow!("cannot install signal handlers: {e}")))
}

/// Run on a worker thread while this thread reports progress.
pub fn headless(
    mut ctl: Controller,
    scene: &Scene,
    health: Option<&RecordingHealth>,
) -> Result<RunEnd, Failure> {
    ctl.status_snapshots = false;
    let status = Arc::new(Mutex::new(Status::default()));
    let st = Arc::clone(&status);
    // Dropped when the run returns (or panics): the wait below ends at once, not at the next tick.
    let (done, ended) = std::sync::mpsc::channel::<()>();
    let worker = std::thread::Builder::new()
        .name("simulation".into())
        .spawn(move || {
            let _done = done;
            ctl.run(None, Some(st))
        })
        .map_err(|e| Failure::Input(anyhow::anyhow!("cannot start the simulation thread: {e}")))?;
    let mut progress = Progress::new(&scene.name);
    let mut warned = false;
    // Once, when the recording's disk runs low (it stops at the reserve, saying so).
    let mut warn_low = |progress: &mut Progress| {
        if let Some(h) = health
            && !warned
            && let Some(sp) = h.space().filter(|s| s.low())
        {
            warned = true;
            progress.note(&format!("warning: {}", sp.warning(&h.path)));
        }
    };
    while let Err(std::sync::mpsc::RecvTimeoutError::Timeout) =
        ended.recv_timeout(Duration::from_millis(100))
    {
        warn_low(&mut progress);
        let s = status.lock().expect("status lock").clone();
        let (frac, detail) = fraction(scene, &s);
        progress.update(frac, &detail);
    }
    warn_low(&mut progress);
    progress.done();
    worker
        .join()
        .map_err(|_| Failure::Check(anyhow::anyhow!("the simulation thread panicked")))
}

fn fraction(scene: &Scene, s: &Status) -> (f64, String) {
    // The speed is known after the first quarter second of stepping; until then, none.
    let rate = if s.steps_per_s > 0.0 {
        format!(", {:.3e} steps/s", s.steps_per_s)
    } else {
        String::new()
    };
    if let Some(c) = scene.run.collisions {
        let done = s
            .live
            .iter()
            .find(|(k, _)| *k == "collisions")
            .map_or(0.0, |x| x.1);
        return (done / c as f64, format!("{done:.0}/{c} collisions{rate}"));
    }
    let t_end = scene.run.t_end.unwrap_or(f64::INFINITY);
    (s.t / t_end, format!("t = {:.4}/{t_end}{rate}", s.t))
}

/// Print the results and pick the exit status: 1 if the run was unstable or its recording
/// failed (a batch job must not take a lost recording for a good one).
pub fn report(
    end: &RunEnd,
    json: bool,
    recording: Option<&RecordingHealth>,
    name: &str,
) -> CliResult {
    let mut out = end.summary.clone();
    if let Some(obj) = out.as_object_mut() {
        if let Some(h) = recording {
            obj.insert("recording".into(), h.json());
        }
        obj.insert(
            "end".into(),
            serde_json::to_value(&end.reason).expect("serialisable"),
        );
        obj.insert("wall_s".into(), end.wall_s.into());
        obj.insert("t".into(), end.t.into());
        let grains = obj.get("grains").and_then(|g| g.as_f64()).unwrap_or(1.0);
        let steps = end.index as f64;
        let key = if obj.contains_key("collisions") {
            "events_per_s"
        } else {
            "grain_steps_per_s"
        };
        let per = if key == "events_per_s" {
            steps
        } else {
            steps * grains
        };
        obj.insert(key.into(), (per / end.wall_s.max(1e-12)).into());
    }
    // The TUI prints the person's summary; scripts driving it (scripts/tui_runs.py) get the
    // `--json` object in this file.
    if let Some(path) = std::env::var_os("GRAINLINE_SUMMARY_JSON").filter(|_| !json) {
        let text = serde_json::to_string_pretty(&out).expect("serialisable");
        if let Err(e) = std::fs::write(&path, text) {
            eprintln!(
                "warning: GRAINLINE_SUMMARY_JSON: cannot write {}: {e}",
                std::path::Path::new(&path).display()
            );
        }
    }
    // The run and its recording are finished: a reader that closed the pipe early
    // (`| head`) loses only the rest of this text, never the run (no panic on EPIPE).
    {
        use std::io::Write;
        let mut o = std::io::stdout().lock();
        let _ = if json {
            writeln!(
                o,
                "{}",
                serde_json::to_string_pretty(&out).expect("serialisable")
            )
        } else {
            super::summary::lines(name, &out)
                .iter()
                .try_for_each(|line| writeln!(o, "{line}"))
        };
    }
    if let Some((h, e)) = recording.and_then(|h| Some((h, h.error()?))) {
        let kept = if h.finished() {
            format!(
                "it is finished with the {} frames written before",
                h.frames()
            )
        } else {
            format!(
                "it is readable up to its last whole chunk ({} frames)",
                h.frames()
            )
        };
        if let EndReason::Unstable(msg) = &end.reason {
            eprintln!("grainline: run stopped, unstable: {msg}");
        }
        return Err(Failure::Check(anyhow::anyhow!("{e}; {kept}")));
    }
    match &end.reason {
        EndReason::Unstable(msg) => Err(Failure::Check(anyhow::anyhow!(
            "run stopped, unstable: {msg}"
        ))),
        EndReason::Interrupted => {
            eprintln!(
                "interrupted at step {} (t = {}); results so far above",
                end.index, end.t
            );
            Ok(())
        }
        EndReason::Finished => Ok(()),
    }
}

/// The resolved scene as TOML, or as JSON with the same nesting as the scene file, and what
/// the run will cost (TOML comments; JSON `estimate`).
pub fn print_resolved(scene: &Scene, json: bool) {
    let text = scene::emit::to_toml(scene);
    let est = scene::budget::estimate(scene);
    let limit = scene::budget::memory_limit();
    if json {
        let v: toml::Value = toml::from_str(&text).expect("emitted scene is valid toml");
        let mut v = serde_json::to_value(&v).expect("toml values serialise");
        let mut e = serde_json::to_value(&est).expect("serialisable");
        e["memory_limit"] = serde_json::to_value(&limit).expect("serialisable");
        v["estimate"] = e;
        println!(
            "{}",
            serde_json::to_string_pretty(&v).expect("serialisable")
        );
    } else {
        print!("{text}");
        print!("{}", scene::budget::describe(&est, limit.as_ref()));
    }
}
