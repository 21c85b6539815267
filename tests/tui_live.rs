//! The live view against a real controller thread driven by a mock Simulation: keys pause,
//! step, steer, toggle recording, restart and quit, and the recording sink sees all of it.

use crossterm::event::{KeyCode, KeyEvent};
use grainline::run::{EndReason, Steer};
use grainline::scene;
use grainline::tui::{App, Theme};
use std::time::{Duration, Instant};

#[path = "support/tui_mock.rs"]
mod tui_mock;
use tui_mock::hooks;

fn key(app: &mut App, c: KeyCode) {
    app.handle_key(KeyEvent::from(c));
}

fn typed(app: &mut App, text: &str) {
    for c in text.chars() {
        key(app, KeyCode::Char(c));
    }
    key(app, KeyCode::Enter);
}

/// Tick the app (as the draw loop does) until `cond` holds, or fail after 10 s.
fn wait(app: &mut App, what: &str, cond: impl Fn(&App) -> bool) {
    let start = Instant::now();
    loop {
        app.tick(0.02);
        if cond(app) {
            return;
        }
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "timed out waiting for {what}"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn index(app: &App) -> u64 {
    app.live.as_ref().unwrap().state.status.index
}

#[test]
fn pause_step_resume_quit_finishes_the_recording() {
    let loaded = scene::load("chain-sonic-b1e-5", &[]).unwrap();
    let (hooks, sinks) = hooks(false, None);
    let mut app = App::live(loaded, hooks, Theme::plain(), grainline::tui::Speed::Max).unwrap();
    wait(&mut app, "the run to start", |a| index(a) > 0);
    key(&mut app, KeyCode::Char(' '));
    wait(&mut app, "pause", |a| {
        a.live.as_ref().unwrap().state.status.paused
    });
    let i0 = index(&app);
    std::thread::sleep(Duration::from_millis(150));
    app.tick(0.15);
    assert_eq!(index(&app), i0, "a paused run does not advance");
    key(&mut app, KeyCode::Char('s'));
    wait(&mut app, "one step", |a| index(a) == i0 + 1);
    key(&mut app, KeyCode::Char('S'));
    wait(&mut app, "100 steps", |a| index(a) == i0 + 101);
    key(&mut app, KeyCode::Char(' '));
    wait(&mut app, "resume", |a| index(a) > i0 + 1000);
    assert!(
        !app.live.as_ref().unwrap().state.pulse.is_empty(),
        "the pulse history grows"
    );
    // Steering a chain is refused by the TUI before it reaches the engine.
    key(&mut app, KeyCode::Char(']'));
    assert!(
        app.message
            .as_ref()
            .is_some_and(|(m, err)| *err && m.contains("no thermal walls"))
    );
    key(&mut app, KeyCode::Char('q'));
    assert!(app.quit);
    app.shutdown();
    assert_eq!(app.ends.len(), 1);
    assert_eq!(app.ends[0].reason, EndReason::Interrupted);
    let sinks = sinks.lock().unwrap();
    let rec = sinks[0].lock().unwrap();
    assert!(rec.end.is_some(), "the recording was finished");
    assert_eq!(
        rec.frames.len() as u64,
        app.ends[0].index,
        "every step was recorded"
    );
}

#[test]
fn gas_steering_is_recorded_and_restart_makes_a_new_recording() {
    let loaded = scene::load("gas-m-3-6", &[]).unwrap();
    let (hooks, sinks) = hooks(true, None);
    let mut app = App::live(loaded, hooks, Theme::plain(), grainline::tui::Speed::Max).unwrap();
    wait(&mut app, "the run to start", |a| index(a) > 0);
    key(&mut app, KeyCode::Char(']'));
    key(&mut app, KeyCode::Char('G'));
    key(&mut app, KeyCode::Char(':'));
    typed(&mut app, "t_right=7");
    key(&mut app, KeyCode::Char(':'));
    typed(&mut app, "chain.grains=5");
    assert!(
        app.message
            .as_ref()
            .is_some_and(|(m, err)| *err && m.contains("cannot change mid-run"))
    );
    // Out of range for model M: refused with the message `--set` gives, nothing sent.
    key(&mut app, KeyCode::Char(':'));
    typed(&mut app, "gamma=5");
    let msg = app.message.clone().expect("a message");
    assert!(msg.1, "an error: {msg:?}");
    let cli = scene::load("gas-m-3-6", &["effects.dissipation.gamma=5".into()])
        .map(|_| ())
        .expect_err("the CLI refuses it too")
        .to_string();
    assert!(
        msg.0.contains(cli.rsplit(": ").next().unwrap()),
        "{} vs {cli}",
        msg.0
    );
    let first = sinks.lock().unwrap()[0].clone();
    wait(&mut app, "three steers recorded", |_| {
        first.lock().unwrap().steers.len() == 3
    });
    let steers: Vec<Steer> = first
        .lock()
        .unwrap()
        .steers
        .iter()
        .map(|s| s.2.clone())
        .collect();
    // Scaled by 1.1 and kept to 6 significant digits (not 3.3000000000000003).
    let t_left = 3.3;
    assert_eq!(
        steers,
        vec![
            Steer::WallTemperatures {
                t_left,
                t_right: 6.0
            },
            Steer::Gamma(2e-4),
            Steer::WallTemperatures {
                t_left,
                t_right: 7.0
            },
        ]
    );
    key(&mut app, KeyCode::Char('R'));
    wait(&mut app, "recording off", |a| {
        !a.live.as_ref().unwrap().state.status.recording
    });
    key(&mut app, KeyCode::Char('r'));
    assert_eq!(app.ends.len(), 1, "restart ends the first run");
    // The restart starts from the parameters as they were changed.
    let g = app
        .live
        .as_ref()
        .unwrap()
        .state
        .loaded
        .scene
        .gas()
        .unwrap()
        .gas
        .clone();
    let w = g.walls.unwrap();
    assert_eq!((w.t_left, w.t_right), (3.3, 7.0));
    assert_eq!(g.dissipation.unwrap().gamma, 2e-4);
    assert!(first.lock().unwrap().end.is_some());
    wait(&mut app, "the second run", |a| index(a) > 0);
    assert_eq!(
        sinks.lock().unwrap().len(),
        2,
        "a restart opens a new recording"
    );
    app.shutdown();
}

#[test]
fn a_crashing_engine_is_shown_not_fatal() {
    let loaded = scene::load("chain-sonic-b1e-5", &[]).unwrap();
    let (hooks, _) = hooks(false, Some(500));
    let mut app = App::live(loaded, hooks, Theme::plain(), grainline::tui::Speed::Max).unwrap();
    wait(&mut app, "the crash", |a| {
        a.live.as_ref().unwrap().crashed.is_some()
    });
    let mut term = ratatui::Terminal::new(ratatui::backend::TestBackend::new(80, 24)).unwrap();
    term.draw(|f| f.render_widget(&app, f.area())).unwrap();
    let top: String = (0..80)
        .map(|x| term.backend().buffer()[(x, 0)].symbol().to_string())
        .collect();
    assert!(top.contains("crashed: mock engine blew up"), "{top}");
    key(&mut app, KeyCode::Esc);
    assert!(app.quit, "Esc quits a run started from the command line");
}
