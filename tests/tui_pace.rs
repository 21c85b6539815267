//! Watching a run: the controller's pace in simulated time, the speed keys from a typed cap,
//! the `:` prompt's answers, and the parameter form's effect toggle and Esc question.

use crossterm::event::{KeyCode, KeyEvent};
use grainline::run::{Command, Controller, RunMeta, Status, Steer};
use grainline::scene;
use grainline::tui::form::Form;
use grainline::tui::{App, Hooks, Mode, Speed, Theme};
use std::sync::mpsc::channel;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

#[path = "support/tui_mock.rs"]
mod tui_mock;
use tui_mock::Mock;

fn mock_hooks(gas: bool) -> (Hooks, tui_mock::Sinks) {
    tui_mock::hooks(gas, None)
}

fn key(app: &mut App, c: KeyCode) {
    app.handle_key(KeyEvent::from(c));
}

fn prompt(app: &mut App, text: &str) {
    key(app, KeyCode::Char(':'));
    for c in text.chars() {
        key(app, KeyCode::Char(c));
    }
    key(app, KeyCode::Enter);
}

fn message(app: &App) -> String {
    app.message.clone().map(|m| m.0).unwrap_or_default()
}

fn render(app: &App, w: u16, h: u16) -> String {
    let mut term = ratatui::Terminal::new(ratatui::backend::TestBackend::new(w, h)).unwrap();
    term.draw(|f| f.render_widget(app, f.area())).unwrap();
    let buf = term.backend().buffer();
    (0..h)
        .map(|y| (0..w).map(|x| buf[(x, y)].symbol()).collect::<String>() + "\n")
        .collect()
}

/// The pace holds simulated time to pace × wall time. A behaviour test of the controller
/// (not a benchmark): the mock could go ~1000× faster, so all it measures is the pacing; the
/// window is 4 s and the tolerance 10 %, so a loaded machine (a thread held up for a few
/// tens of ms) still passes, while no pacing (or pacing in steps, or a 2× error) fails.
#[test]
fn the_pace_holds_simulated_time_per_wall_second() {
    let scene = scene::load("chain-sonic-b1e-5", &[]).unwrap().scene;
    let ctl = Controller::new(
        Box::new(Mock {
            gas: false,
            i: 0,
            panic_at: None,
        }),
        RunMeta::for_scene(&scene),
    );
    let (tx, rx) = channel();
    let status = Arc::new(Mutex::new(Status::default()));
    let st = status.clone();
    let pace = 2.5;
    tx.send(Command::Pace(Some(pace))).unwrap();
    let h = std::thread::spawn(move || ctl.run(Some(rx), Some(st)));
    let t_now = || status.lock().unwrap().t;
    std::thread::sleep(Duration::from_millis(500));
    let (w0, t0) = (Instant::now(), t_now());
    std::thread::sleep(Duration::from_secs(4));
    let (w1, t1) = (Instant::now(), t_now());
    let got = (t1 - t0) / w1.duration_since(w0).as_secs_f64();
    // Back to as fast as possible: simulated time races ahead of the pace at once.
    tx.send(Command::Pace(None)).unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let t2 = t_now();
    tx.send(Command::Stop).unwrap();
    h.join().unwrap();
    assert!(
        (got - pace).abs() <= 0.1 * pace,
        "paced at {pace} t/s, measured {got} t/s"
    );
    assert!(t2 - t1 > 2.0 * pace, "max is not paced: {t1} → {t2}");
}

#[test]
fn runs_start_at_the_scenes_pace_and_restart_keeps_the_speed() {
    let loaded = scene::load("chain-sonic-b1e-5", &[]).unwrap();
    let t_end = loaded.scene.run.t_end.unwrap();
    let (hooks, _) = mock_hooks(false);
    let mut app = App::live(loaded, hooks, Theme::plain(), Speed::Auto).unwrap();
    let speed = app.live.as_ref().unwrap().state.speed;
    let Speed::Pace(p) = speed else {
        panic!("a paced start, got {speed:?}")
    };
    assert!((p - t_end / 30.0).abs() < 1e-3 * p, "{p} vs {t_end}/30");
    assert!(render(&app, 80, 24).contains("pace 7.333 t/s"));
    key(&mut app, KeyCode::Char('m'));
    assert_eq!(app.live.as_ref().unwrap().state.speed, Speed::Max);
    key(&mut app, KeyCode::Char('m'));
    assert_eq!(app.live.as_ref().unwrap().state.speed, Speed::Pace(p));
    key(&mut app, KeyCode::Char('-'));
    key(&mut app, KeyCode::Char('r'));
    assert_eq!(app.ends.len(), 1, "restarted");
    let Speed::Pace(half) = app.live.as_ref().unwrap().state.speed else {
        panic!("still paced after a restart")
    };
    assert!((half - p / 2.0).abs() < 1e-5 * p, "{half} vs {p}/2");
    app.shutdown();
}

/// `:rate=2000` is shown as the cap in force, and `-` / `+` move it from there, both ways.
#[test]
fn plus_and_minus_move_a_typed_rate() {
    let loaded = scene::load("gas-m-3-6", &[]).unwrap();
    let (hooks, _) = mock_hooks(true);
    let mut app = App::live(loaded, hooks, Theme::plain(), Speed::Max).unwrap();
    prompt(&mut app, "rate=2000");
    let speed = |a: &App| a.live.as_ref().unwrap().state.speed;
    assert_eq!(speed(&app), Speed::Rate(2000.0));
    let screen = render(&app, 80, 24);
    let row = screen
        .lines()
        .find(|l| l.contains("speed cap"))
        .unwrap_or("");
    assert!(row.contains("2000/s"), "{screen}");
    assert!(screen.contains("2000 events/s"), "{screen}");
    key(&mut app, KeyCode::Char('-'));
    assert_eq!(speed(&app), Speed::Rate(1000.0));
    key(&mut app, KeyCode::Char('+'));
    key(&mut app, KeyCode::Char('+'));
    assert_eq!(speed(&app), Speed::Rate(4000.0));
    // The controller goes at the cap: ~4000 events per second, not as fast as possible.
    let idx = |a: &App| a.live.as_ref().unwrap().state.status.index;
    for _ in 0..20 {
        app.tick(0.05);
        std::thread::sleep(Duration::from_millis(50));
    }
    let i0 = idx(&app);
    for _ in 0..20 {
        app.tick(0.05);
        std::thread::sleep(Duration::from_millis(50));
    }
    let di = idx(&app) - i0;
    assert!(di < 12_000, "capped at 4000/s, went {di} events in ~1 s");
    app.shutdown();
}

#[test]
fn the_prompt_quotes_what_was_typed_and_knows_its_keys() {
    let loaded = scene::load("gas-m-3-6", &[]).unwrap();
    let (hooks, sinks) = mock_hooks(true);
    let mut app = App::live(loaded, hooks, Theme::plain(), Speed::Max).unwrap();
    prompt(&mut app, "gamma=2");
    let m = message(&app);
    assert!(m.starts_with("`gamma=2`: "), "{m}");
    assert!(!m.contains("--set"), "{m}");
    prompt(&mut app, "foo=3");
    let m = message(&app);
    assert!(
        m.contains("`foo`: unknown key") && m.contains("t_left"),
        "{m}"
    );
    prompt(&mut app, "chain.grains=5");
    assert!(message(&app).contains("cannot change mid-run"));
    prompt(&mut app, "T_left=4");
    assert!(message(&app).starts_with("changed"), "{}", message(&app));
    let first = sinks.lock().unwrap()[0].clone();
    let start = Instant::now();
    while first.lock().unwrap().steers.is_empty() && start.elapsed() < Duration::from_secs(10) {
        app.tick(0.02);
        std::thread::sleep(Duration::from_millis(10));
    }
    let steer = first.lock().unwrap().steers[0].2.clone();
    assert_eq!(
        steer,
        Steer::WallTemperatures {
            t_left: 4.0,
            t_right: 6.0
        }
    );
    prompt(&mut app, "pace=0");
    assert!(message(&app).starts_with("`pace=0`:"), "{}", message(&app));
    app.shutdown();

    // A chain run's prompt offers only what a chain can change.
    let loaded = scene::load("chain-sonic-b1e-5", &[]).unwrap();
    let (h, _) = mock_hooks(false);
    let mut app = App::live(loaded, h, Theme::plain(), Speed::Max).unwrap();
    key(&mut app, KeyCode::Char(':'));
    let screen = render(&app, 80, 24);
    let last = screen.lines().last().unwrap();
    assert!(last.contains("pace=") && !last.contains("t_left"), "{last}");
    key(&mut app, KeyCode::Esc);
    prompt(&mut app, "foo=3");
    let m = message(&app);
    assert!(m.contains("unknown") && !m.contains("gamma"), "{m}");
    app.shutdown();
}

fn walls(f: &Form) -> Option<(f64, f64)> {
    f.current
        .scene
        .gas()?
        .gas
        .walls
        .map(|w| (w.t_left, w.t_right))
}

fn select(f: &mut Form, key: &str) {
    f.selected = f.keys.iter().position(|k| k.key == key).unwrap();
}

#[test]
fn switching_an_effect_off_and_on_keeps_its_values() {
    let mut f = Form::new(scene::load("gas-m-3-6", &[]).unwrap());
    let before = walls(&f).expect("gas-m-3-6 has walls");
    assert_eq!(before, (3.0, 6.0));
    select(&mut f, "effects.walls");
    f.begin_edit();
    assert_eq!(walls(&f), None, "switched off");
    assert_eq!(f.value_of(f.keys[f.selected]), "off");
    f.begin_edit();
    assert!(f.error.is_none(), "{:?}", f.error);
    assert_eq!(walls(&f), Some(before), "switched on with its values");
    // Off again, then one key typed: the table comes back with the other value it had.
    f.begin_edit();
    assert!(f.assign("effects.walls.t_left=3.5"));
    assert_eq!(walls(&f), Some((3.5, 6.0)));
}

#[test]
fn esc_with_unsaved_edits_asks() {
    let mut app = App::picker(Hooks::default(), Theme::plain());
    key(&mut app, KeyCode::Char('e'));
    assert_eq!(app.mode, Mode::Form);
    // No edits: Esc goes straight back.
    key(&mut app, KeyCode::Esc);
    assert_eq!(app.mode, Mode::Picker);
    key(&mut app, KeyCode::Char('e'));
    prompt(&mut app, "chain.grains=300");
    assert_eq!(app.form.as_ref().unwrap().sets.len(), 1);
    key(&mut app, KeyCode::Esc);
    assert_eq!(app.mode, Mode::Form, "asks first");
    assert!(render(&app, 80, 24).contains("drop 1 unsaved edit(s)"));
    key(&mut app, KeyCode::Char('n'));
    assert_eq!(app.mode, Mode::Form);
    assert_eq!(app.form.as_ref().unwrap().sets.len(), 1, "edits kept");
    key(&mut app, KeyCode::Esc);
    key(&mut app, KeyCode::Char('y'));
    assert_eq!(app.mode, Mode::Picker);
}
