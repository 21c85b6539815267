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

#[test]
fn sink_for_goes_on_without_a_stream() {
    let args = RerunArgs {
        rerun: Some("spawn".into()),
        rerun_rate: 30.0,
        rerun_viewer: Some("/nonexistent/bin/rerun".into()),
    };
    // Port 9876 may be taken by a real viewer on a developer machine: then spawn streams to
    // it, which is also "the run goes on". Either way there is no error.
    let sink = sink_for(&args, &rerun_support::meta("gas")).expect("not fatal");
    drop(sink);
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
