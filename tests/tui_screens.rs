//! Screen snapshots on ratatui's TestBackend: picker, form, chain and gas live views, replay,
//! help overlay, at 80x24, 60x20 and 120x40 (and a too-small terminal). Snapshots are plain text in
//! tests/snapshots/; `UPDATE_SNAPSHOTS=1 cargo test --test tui_screens` rewrites them.

use crossterm::event::{KeyCode, KeyEvent};
use grainline::replay::TrackPoint;
use grainline::run::{ChainFrame, Frame, GasEventKind, GasFrame, Snapshot, Status, Steer};
use grainline::scene;
use grainline::tui::{App, Hooks, LiveRun, LiveState, MemorySource, Mode, Speed, Theme, meta_for};
use ratatui::style::Color;
use ratatui::{Terminal, backend::TestBackend};
use std::sync::Arc;

#[path = "support/snapshot.rs"]
mod snapshot;
use snapshot::check;

fn render(app: &App, w: u16, h: u16) -> String {
    let mut term = Terminal::new(TestBackend::new(w, h)).unwrap();
    term.draw(|f| f.render_widget(app, f.area())).unwrap();
    let buf = term.backend().buffer();
    let mut out = String::new();
    for y in 0..h {
        let mut line = String::new();
        for x in 0..w {
            line.push_str(buf[(x, y)].symbol());
        }
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}

fn both(name: &str, app: &App) {
    check(&format!("{name}_80x24"), &render(app, 80, 24));
    check(&format!("{name}_60x20"), &render(app, 60, 20));
    check(&format!("{name}_120x40"), &render(app, 120, 40));
}

fn key(app: &mut App, c: KeyCode) {
    app.handle_key(KeyEvent::from(c));
}

fn preset(name: &str) -> scene::Loaded {
    scene::load(name, &[]).unwrap()
}

/// A chain run part-way: the pulse at grain ≈ 0.8 t, a bump of velocities around it.
pub fn chain_state() -> LiveState {
    let mut s = LiveState::new(preset("chain-sonic-b1e-5"));
    s.speed = Speed::Pace(7.333);
    for k in 0..=120 {
        let t = k as f64;
        let p = (0.8 * t).floor();
        let velocities: Vec<f64> = (0..200)
            .map(|i| 0.6 * (-((i as f64 + 1.0 - p) / 2.5).powi(2)).exp())
            .collect();
        s.absorb(Status {
            index: k * 1000,
            t,
            recording: true,
            steps_per_s: 1.234e6,
            grain_steps_per_s: 2.468e8,
            live: vec![
                ("pulse_grain", p),
                ("pulse_speed", 0.8123),
                ("bca_speed", 0.82),
                ("rel_error", -0.0094),
                ("energy", 0.5),
                ("energy_drift", 1.2e-9),
            ],
            snapshot: Snapshot {
                index: k * 1000,
                t,
                positions: vec![0.0; 200],
                velocities,
                profile: vec![],
                extent: 200.0,
            },
            ..Status::default()
        });
    }
    s
}

/// A gas run: wall ledgers growing linearly (no q_* names: the view derives the rates).
pub fn gas_state() -> LiveState {
    let mut s = LiveState::new(preset("gas-m-3-6"));
    s.speed = Speed::Rate(2000.0);
    for k in 0..=200u64 {
        let t = k as f64 * 10.0;
        let w = (k as f64 * 0.7).sin();
        s.absorb(Status {
            index: k * 5000,
            t,
            steps_per_s: 4.2e5,
            live: vec![
                ("e_inj_left", 3.0 * t),
                ("e_abs_left", 2.9 * t - w),
                ("e_inj_right", 6.0 * t),
                ("e_abs_right", 6.05 * t + w),
                ("e_dis", 0.05 * t),
                ("rho2", 1.0213),
                ("collisions_per_s", 3.1e6),
            ],
            snapshot: Snapshot {
                profile: (0..20).map(|b| 3.0 + 3.0 * b as f64 / 19.0).collect(),
                extent: 1000.0,
                ..Snapshot::default()
            },
            ..Status::default()
        });
    }
    s
}

fn live_app(state: LiveState) -> App {
    let mut app = App::picker(Hooks::default(), Theme::plain());
    app.live = Some(LiveRun::detached(state));
    app.mode = Mode::Live;
    app
}

#[test]
fn picker_screens() {
    let mut app = App::picker(Hooks::default(), Theme::plain());
    both("picker", &app);
    key(&mut app, KeyCode::Tab);
    key(&mut app, KeyCode::Down);
    both("picker_gas", &app);
}

#[test]
fn form_screen_shows_cli_messages() {
    let mut app = App::picker(Hooks::default(), Theme::plain());
    key(&mut app, KeyCode::Char('e'));
    assert_eq!(app.mode, Mode::Form);
    // chain.grains is the 4th chain key: set it to 1 (invalid), then 300 (valid).
    for _ in 0..3 {
        key(&mut app, KeyCode::Down);
    }
    key(&mut app, KeyCode::Enter);
    for _ in 0..5 {
        key(&mut app, KeyCode::Backspace);
    }
    key(&mut app, KeyCode::Char('1'));
    key(&mut app, KeyCode::Enter);
    let err = app.form.as_ref().unwrap().error.clone().unwrap();
    assert_eq!(
        err,
        "--set chain.grains=1: `chain.grains` = 1: expected a whole number in [2, 1e9]"
    );
    both("form_error", &app);
    assert_eq!(
        app.form.as_ref().unwrap().editing.as_deref(),
        Some("1"),
        "the typed text stays for fixing"
    );
    key(&mut app, KeyCode::Backspace);
    for c in "300".chars() {
        key(&mut app, KeyCode::Char(c));
    }
    key(&mut app, KeyCode::Enter);
    let f = app.form.as_ref().unwrap();
    assert!(f.error.is_none());
    assert_eq!(f.current.scene.chain().unwrap().chain.grains, 300);
}

#[test]
fn chain_live_screens() {
    let mut app = live_app(chain_state());
    both("chain_live", &app);
    // The `:` prompt offers only what a chain can change; an unknown key says so in full.
    key(&mut app, KeyCode::Char(':'));
    both("chain_prompt", &app);
    for c in "foo=3".chars() {
        key(&mut app, KeyCode::Char(c));
    }
    key(&mut app, KeyCode::Enter);
    both("chain_prompt_error", &app);
}

#[test]
fn form_asks_before_esc_drops_edits() {
    let mut app = App::picker(Hooks::default(), Theme::plain());
    key(&mut app, KeyCode::Char('e'));
    key(&mut app, KeyCode::Char(':'));
    for c in "chain.grains=300".chars() {
        key(&mut app, KeyCode::Char(c));
    }
    key(&mut app, KeyCode::Enter);
    key(&mut app, KeyCode::Esc);
    assert_eq!(app.mode, Mode::Form);
    both("form_confirm", &app);
}

#[test]
fn gas_live_screens() {
    both("gas_live", &live_app(gas_state()));
}

#[test]
fn missing_live_names_show_dashes() {
    let mut s = LiveState::new(preset("chain-sonic-b1e-5"));
    s.absorb(Status {
        t: 1.0,
        ..Status::default()
    });
    let screen = render(&live_app(s), 80, 24);
    assert!(screen.contains("BCA speed     –"), "{screen}");
    let mut g = LiveState::new(preset("gas-m-3-6"));
    g.absorb(Status {
        t: 1.0,
        ..Status::default()
    });
    let screen = render(&live_app(g), 80, 24);
    assert!(
        screen.contains("Q_hot: no data") && screen.contains("no profile yet"),
        "{screen}"
    );
}

#[test]
fn help_overlay_screens() {
    let mut app = live_app(chain_state());
    key(&mut app, KeyCode::Char('?'));
    assert!(app.help);
    both("help_live", &app);
    key(&mut app, KeyCode::Esc);
    assert!(!app.help && app.mode == Mode::Live);
}

pub fn chain_source(verified: Option<Vec<bool>>) -> MemorySource {
    let loaded = preset("chain-sonic-b1e-5");
    let frames = (1..=400u64)
        .map(|i| {
            let t = i as f64 * 0.25;
            Frame::Chain(ChainFrame {
                step: i,
                t,
                energy: 0.5 + 1e-9 * t,
                pulse_grain: (0.8 * t) as u32,
                max_velocity: 0.6,
                digest: i,
            })
        })
        .collect();
    let mut snapshots = std::collections::BTreeMap::new();
    let velocities = (0..200).map(|i| if i == 40 { 0.6 } else { 0.0 }).collect();
    snapshots.insert(
        199,
        Snapshot {
            index: 200,
            t: 50.0,
            velocities,
            ..Snapshot::default()
        },
    );
    // What a re-simulation reads from the engine at each frame's step.
    let track = (1..=400u64)
        .map(|i| {
            let t = i as f64 * 0.25;
            let c = 0.8405 + 1e-4 / t;
            TrackPoint {
                index: i,
                t,
                live: vec![
                    ("pulse_grain", (0.8 * t).floor()),
                    ("max_velocity", 0.6),
                    ("pulse_speed", c),
                    ("bca_speed", 0.8201),
                    ("rel_error", (0.8201 - c).abs() / 0.8201),
                    ("energy", 0.5 + 1e-9 * t),
                    ("energy_drift", 2e-9 * t),
                ],
            }
        })
        .collect();
    MemorySource {
        meta: meta_for(&loaded.scene),
        frames,
        snapshots,
        verified,
        steers: vec![],
        track: Some(Arc::new(track)),
    }
}

#[test]
fn replay_screens() {
    let mut verified = vec![true; 400];
    verified[300] = false;
    let mut app = App::replay(
        Box::new(chain_source(Some(verified))),
        Hooks::default(),
        Theme::plain(),
    )
    .unwrap();
    key(&mut app, KeyCode::Char(':'));
    for c in "200".chars() {
        key(&mut app, KeyCode::Char(c));
    }
    key(&mut app, KeyCode::Enter);
    assert_eq!(app.replay.as_ref().unwrap().pos, 199);
    both("replay_chain", &app);
}

/// Gas frames with a ledger whose differences are noisy, and a track of the engine's rates.
fn gas_frames(n: u64) -> Vec<Frame> {
    (1..=n)
        .map(|i| {
            let t = i as f64;
            Frame::Gas(GasFrame {
                event: i,
                t,
                kind: GasEventKind::Collision,
                grain: 0,
                e_inj_left: 3.0 * t,
                e_abs_left: 2.0 * t,
                e_inj_right: t + (i % 2) as f64,
                e_abs_right: 2.0 * t,
                e_dis: 0.1 * t,
                digest: 0,
            })
        })
        .collect()
}

fn gas_track(n: u64) -> Vec<TrackPoint> {
    (1..=n)
        .filter(|i| i % 10 == 0)
        .map(|i| TrackPoint {
            index: i,
            t: i as f64,
            live: vec![
                ("q_hot", 2.0 + 1.0 / i as f64),
                ("q_cold", 1.5),
                ("dissipation_rate", 0.1),
            ],
        })
        .collect()
}

#[test]
fn gas_replay_charts_are_the_engines_rates() {
    let loaded = preset("gas-m-3-6");
    let src = |track: Option<Vec<TrackPoint>>| MemorySource {
        meta: meta_for(&loaded.scene),
        frames: gas_frames(100),
        snapshots: Default::default(),
        verified: None,
        steers: vec![],
        track: track.map(Arc::new),
    };
    // No track yet: no rate from frame differences (another estimator, and spiky).
    let mut app = App::replay(Box::new(src(None)), Hooks::default(), Theme::plain()).unwrap();
    key(&mut app, KeyCode::End);
    let r = app.replay.as_ref().unwrap();
    assert!(r.view.q_hot.is_empty() && !r.tracked());
    // With it: the chart holds exactly the engine's numbers up to the frame shown.
    let mut app = App::replay(
        Box::new(src(Some(gas_track(100)))),
        Hooks::default(),
        Theme::plain(),
    )
    .unwrap();
    key(&mut app, KeyCode::End);
    let r = app.replay.as_ref().unwrap();
    assert!(r.tracked());
    assert_eq!(r.view.q_hot.last(), Some((100.0, 2.0 + 1.0 / 100.0)));
    assert_eq!(r.view.q_cold.last(), Some((100.0, 1.5)));
    assert_eq!(r.view.dis_rate.last(), Some((100.0, 0.1)));
    key(&mut app, KeyCode::Home);
    for _ in 0..45 {
        key(&mut app, KeyCode::Right);
    }
    let r = app.replay.as_ref().unwrap();
    assert_eq!(r.view.q_hot.last(), Some((40.0, 2.0 + 1.0 / 40.0)));
    let screen = render(&app, 80, 24);
    assert!(screen.contains("not verified"), "{screen}");
}

#[test]
fn too_small_terminal_says_so() {
    let app = App::picker(Hooks::default(), Theme::plain());
    let s = render(&app, 30, 8);
    assert!(s.contains("needs at least 40x10"), "{s}");
}

/// A gas recording with a wall change, a γ change and a stretch recorded with recording off.
fn gas_source_with_changes() -> MemorySource {
    let loaded = preset("gas-m-3-6");
    let frames = (1..=300u64)
        .filter(|i| !(121..=180).contains(i))
        .map(|i| {
            let t = i as f64;
            Frame::Gas(GasFrame {
                event: i,
                t,
                kind: GasEventKind::Collision,
                grain: 0,
                e_inj_left: 3.0 * t,
                e_abs_left: 2.9 * t,
                e_inj_right: 6.0 * t,
                e_abs_right: 6.05 * t + 3.0 * (0.1 * t).sin(),
                e_dis: 0.05 * t,
                digest: i,
            })
        })
        .collect();
    let mut snapshots = std::collections::BTreeMap::new();
    snapshots.insert(
        238,
        Snapshot {
            profile: (0..20).map(|b| 3.3 + 3.7 * b as f64 / 19.0).collect(),
            extent: 1000.0,
            ..Snapshot::default()
        },
    );
    MemorySource {
        meta: meta_for(&loaded.scene),
        frames,
        snapshots,
        verified: Some(vec![true; 240]),
        steers: vec![
            (
                50,
                50.0,
                Steer::WallTemperatures {
                    t_left: 3.3,
                    t_right: 6.0,
                },
            ),
            (200, 200.0, Steer::Gamma(2e-4)),
            (
                260,
                260.0,
                Steer::WallTemperatures {
                    t_left: 3.3,
                    t_right: 7.0,
                },
            ),
        ],
        track: Some(Arc::new(
            (1..=300u64)
                .filter(|i| i % 5 == 0)
                .map(|i| {
                    let t = i as f64;
                    TrackPoint {
                        index: i,
                        t,
                        live: vec![
                            ("q_hot", 0.95 + 3.0 / t),
                            ("q_cold", 0.85 - 1.0 / t),
                            ("dissipation_rate", 0.05),
                            ("e_inj_hot", 6.0 * t),
                            ("e_abs_hot", 6.05 * t),
                            ("e_inj_cold", 3.0 * t),
                            ("e_abs_cold", 2.9 * t),
                            ("e_dis", 0.05 * t),
                            ("rho2", 1.02),
                            ("collision_rate", 5.64e5),
                        ],
                    }
                })
                .collect(),
        )),
    }
}

#[test]
fn gas_replay_shows_changes_and_the_recording_gap() {
    let mut app = App::replay(
        Box::new(gas_source_with_changes()),
        Hooks::default(),
        Theme::plain(),
    )
    .unwrap();
    key(&mut app, KeyCode::Char(':'));
    for c in "t=100".chars() {
        key(&mut app, KeyCode::Char(c));
    }
    key(&mut app, KeyCode::Enter);
    let r = app.replay.as_ref().unwrap();
    assert_eq!(
        r.view.walls,
        Some((3.3, 6.0)),
        "the change at t = 50 applies"
    );
    assert_eq!(r.view.gamma, Some(1e-4), "the γ change at t = 200 not yet");
    assert_eq!(r.view.changes.len(), 1);
    // Into the stretch with no frames: the next frame recorded is step 181.
    key(&mut app, KeyCode::Char(':'));
    for c in "150".chars() {
        key(&mut app, KeyCode::Char(c));
    }
    key(&mut app, KeyCode::Enter);
    let r = app.replay.as_ref().unwrap();
    assert_eq!(r.source.frame(r.pos).index(), 181);
    assert!(
        r.view
            .changes
            .last()
            .is_some_and(|c| c.contains("recording off (steps 121…180 missing)")),
        "{:?}",
        r.view.changes
    );
    // Frame 240 of 240 shown = step 300: all three changes, walls 3.3 | 7, γ 2e-4.
    key(&mut app, KeyCode::End);
    let r = app.replay.as_ref().unwrap();
    assert_eq!(r.view.walls, Some((3.3, 7.0)));
    assert_eq!(r.view.gamma, Some(2e-4));
    assert_eq!(r.view.changes.len(), 4);
    // The snapshot frame: one before the end.
    key(&mut app, KeyCode::Left);
    both("replay_gas", &app);
}

#[test]
fn no_color_means_no_colour_anywhere() {
    let colours = |app: &App| {
        let mut term = Terminal::new(TestBackend::new(80, 24)).unwrap();
        term.draw(|f| f.render_widget(app, f.area())).unwrap();
        let buf = term.backend().buffer().clone();
        buf.content()
            .iter()
            .filter(|c| c.fg != Color::Reset || c.bg != Color::Reset)
            .count()
    };
    for theme in [Theme::plain(), Theme { color: true }] {
        let mut app = live_app(gas_state());
        app.theme = theme;
        let n = colours(&app);
        let mut picker = App::picker(Hooks::default(), theme);
        key(&mut picker, KeyCode::Char('?'));
        let m = colours(&picker);
        if theme.color {
            assert!(n > 0 && m > 0, "colour theme draws in colour");
        } else {
            assert_eq!(
                (n, m),
                (0, 0),
                "NO_COLOR: no foreground or background colour"
            );
        }
    }
}

#[test]
fn a_failed_recording_shows_red_in_the_footer_a_stream_warning_yellow() {
    let footer_colour = |error: &str| {
        let mut state = chain_state();
        state.status.sink_errors = vec![error.to_string()];
        let mut app = live_app(state);
        app.theme = Theme { color: true };
        let mut term = Terminal::new(TestBackend::new(100, 24)).unwrap();
        term.draw(|f| f.render_widget(&app, f.area())).unwrap();
        let buf = term.backend().buffer().clone();
        let row: String = (0..100).map(|x| buf[(x, 23)].symbol()).collect();
        assert!(row.contains(&error[..20]), "footer: {row}");
        buf[(2, 23)].fg
    };
    assert_eq!(
        footer_colour(
            "sink stopped: recording failed: r.mcap: write failed: No space left on device (os error 28)"
        ),
        Color::Red
    );
    assert_eq!(
        footer_colour("sink stopped: the rerun viewer went away"),
        Color::Yellow
    );
}
