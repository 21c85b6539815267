//! Where no viewer can be started (no `rerun` executable, no display), `--rerun spawn` gives a
//! clear, non-fatal message that points to `save=` and `connect=`; an unreachable server too.
#![cfg(feature = "rerun")]

mod rerun_support;

use grainline::cli::rerun_args::{RerunArgs, sink_for};
use grainline::rerun_sink::{self, RerunError, RerunOptions, RerunTarget};

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

#[test]
fn spawn_without_a_viewer_is_recoverable_and_says_what_to_do() {
    let opts = RerunOptions {
        viewer: Some("/nonexistent/bin/rerun".into()),
        port: free_port(),
        ..RerunOptions::default()
    };
    let e = rerun_sink::open(&RerunTarget::Spawn, &opts, &rerun_support::meta("chain"))
        .err()
        .expect("no viewer, no sink");
    assert!(matches!(e, RerunError::ViewerUnavailable(_)), "{e}");
    assert!(e.is_recoverable());
    let msg = e.to_string();
    for needle in [
        "--rerun save=FILE.rrd",
        "--rerun connect=",
        "still recording MCAP",
        "/nonexistent/bin/rerun",
    ] {
        assert!(msg.contains(needle), "{needle} missing from: {msg}");
    }
}

fn nothing_on_the_default_port() -> bool {
    std::net::TcpStream::connect_timeout(
        &"127.0.0.1:9876".parse().unwrap(),
        std::time::Duration::from_millis(300),
    )
    .is_err()
}

fn spawn_args() -> RerunArgs {
    RerunArgs {
        rerun: Some("spawn".into()),
        rerun_rate: 30.0,
        rerun_viewer: Some("/nonexistent/bin/rerun".into()),
    }
}

#[test]
fn sink_for_warns_and_goes_on_without_a_stream() {
    let mut warnings = Vec::new();
    let sink = sink_for(&spawn_args(), &rerun_support::meta("gas"), 0, &mut |w| {
        warnings.push(w)
    })
    .expect("not fatal");
    if nothing_on_the_default_port() {
        assert!(sink.is_none());
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert!(
            warnings[0].contains("--rerun save=FILE.rrd"),
            "{warnings:?}"
        );
    } else {
        // A real viewer listens on 9876 (a developer machine): spawn streams to it instead.
        assert!(sink.is_some() && warnings.is_empty());
    }
}

/// From the TUI the warning cannot go to stderr (hidden behind the screen): it shows in the
/// footer, and the run starts with its recording sink.
#[test]
fn tui_run_shows_the_warning_and_keeps_recording() {
    if !nothing_on_the_default_port() {
        return;
    }
    use grainline::run::{MemorySink, SinkRole};
    use grainline::tui::{App, Hooks, Notices, Theme};
    use std::sync::{Arc, Mutex};
    let memory = Arc::new(Mutex::new(MemorySink::default()));
    let m = memory.clone();
    let recording: grainline::tui::SinkFactory = Box::new(move |_| {
        Ok(vec![(
            Box::new(m.clone()) as Box<dyn grainline::run::Sink>,
            SinkRole::Recording,
        )])
    });
    let notices = Notices::default();
    let sinks = grainline::cli::rerun_args::with_stream(recording, spawn_args(), notices.clone());
    let loaded = grainline::scene::load("chain", &["run.t_end=0.5".into()]).unwrap();
    let hooks = Hooks {
        sinks,
        notices,
        ..Hooks::default()
    };
    let mut app = App::live(loaded, hooks, Theme::plain(), grainline::tui::Speed::Max)
        .expect("the run starts");
    let (msg, is_warning) = app.message.clone().expect("a footer message");
    assert!(
        is_warning && msg.contains("cannot spawn the Rerun viewer"),
        "{msg}"
    );
    assert!(msg.contains("--rerun save=FILE.rrd"), "{msg}");
    let t0 = std::time::Instant::now();
    while memory.lock().unwrap().frames.len() < 10 && t0.elapsed().as_secs() < 60 {
        app.tick(0.05);
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    app.shutdown();
    let mem = memory.lock().unwrap();
    assert!(mem.end.is_some(), "the recording was finished");
    assert!(!mem.frames.is_empty(), "and it got the frames");
}

#[test]
fn connect_to_nothing_is_recoverable() {
    let port = free_port();
    let target: RerunTarget = format!("connect=127.0.0.1:{port}").parse().unwrap();
    let e = rerun_sink::open(
        &target,
        &RerunOptions::default(),
        &rerun_support::meta("gas"),
    )
    .err()
    .expect("nothing listens");
    assert!(
        matches!(e, RerunError::Unreachable(_)) && e.is_recoverable(),
        "{e}"
    );
    assert!(e.to_string().contains(&format!("127.0.0.1:{port}")));
}

#[test]
fn save_into_a_missing_directory_is_an_input_error() {
    let target = RerunTarget::Save("/nonexistent/dir/run.rrd".into());
    let e = rerun_sink::open(
        &target,
        &RerunOptions::default(),
        &rerun_support::meta("gas"),
    )
    .err()
    .expect("cannot write there");
    assert!(!e.is_recoverable(), "{e}");
    assert!(e.to_string().contains("/nonexistent/dir"), "{e}");
}
