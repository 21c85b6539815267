//! The terminal: raw mode + alternate screen in, always restored out — on quit, on a panic
//! of the UI thread (a panicking simulation thread is shown instead), and on SIGTERM/SIGHUP
//! /SIGINT, and when the terminal itself goes away (a closed tmux pane or SSH link). The
//! draw → handle-events loop runs at a capped frame rate.

use super::app::App;
use super::tty::{self, Input};
use crossterm::event::{self, Event, KeyEventKind};
use crossterm::{cursor, execute, terminal};
use ratatui::Terminal;
use ratatui::backend::CrosstermBackend;
use ratatui::buffer::Buffer;
use std::io::{self, Stdout};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};
use std::thread::ThreadId;
use std::time::{Duration, Instant};

static UI_THREAD: OnceLock<ThreadId> = OnceLock::new();

fn restore() {
    let _ = terminal::disable_raw_mode();
    let _ = execute!(io::stdout(), terminal::LeaveAlternateScreen, cursor::Show);
}

fn install_panic_hook() {
    let _ = UI_THREAD.set(std::thread::current().id());
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        // Only the UI thread owns the screen; a simulation thread's panic is reported by
        // the view (its join fails) and must not tear the terminal down under the UI.
        if UI_THREAD.get() == Some(&std::thread::current().id()) {
            restore();
            previous(info);
        }
    }));
}

/// Run the App in the real terminal until it quits or a signal arrives; returns the App
/// (with its runs stopped and recordings finished) for the caller to report on.
pub fn run(mut app: App, fps: f64) -> io::Result<App> {
    let signalled = Arc::new(AtomicBool::new(false));
    for sig in [
        signal_hook::consts::SIGTERM,
        signal_hook::consts::SIGHUP,
        signal_hook::consts::SIGINT,
    ] {
        signal_hook::flag::register(sig, signalled.clone())?;
    }
    install_panic_hook();
    terminal::enable_raw_mode()?;
    if let Err(e) = execute!(io::stdout(), terminal::EnterAlternateScreen) {
        restore();
        return Err(e);
    }
    let result = Terminal::new(CrosstermBackend::new(io::stdout())).and_then(|mut term| {
        let r = event_loop(&mut term, &mut app, fps, &signalled);
        app.shutdown();
        r
    });
    restore();
    result.map(|()| app)
}

/// Render the App; write to the terminal only when the screen changed. Ratatui diffs against
/// the previous buffer so only changed cells are sent, but even an empty diff writes ~25
/// bytes of attribute resets and cursor hiding; a frame equal to the one on screen writes
/// nothing (over SSH those idle frames were a tenth of the chain view's bytes).
fn draw(
    term: &mut Terminal<CrosstermBackend<Stdout>>,
    app: &App,
    shown: &mut Option<Buffer>,
) -> io::Result<()> {
    term.autoresize()?;
    let mut frame = term.get_frame();
    let area = frame.area();
    frame.render_widget(app, area);
    let buf = term.current_buffer_mut();
    if shown.as_ref() == Some(&*buf) {
        buf.reset();
        return Ok(());
    }
    *shown = Some(buf.clone());
    term.apply_buffer()?;
    Ok(())
}

fn event_loop(
    term: &mut Terminal<CrosstermBackend<Stdout>>,
    app: &mut App,
    fps: f64,
    signalled: &AtomicBool,
) -> io::Result<()> {
    let frame = Duration::from_secs_f64(1.0 / fps.clamp(0.5, 120.0));
    let mut last = Instant::now();
    let mut next = Instant::now();
    let mut shown = None;
    loop {
        let now = Instant::now();
        app.tick(now.duration_since(last).as_secs_f64());
        last = now;
        draw(term, app, &mut shown)?;
        next = (next + frame).max(Instant::now());
        loop {
            if app.quit || signalled.load(Ordering::Relaxed) {
                return Ok(());
            }
            let wait = next.saturating_duration_since(Instant::now());
            if wait.is_zero() {
                break;
            }
            match tty::wait(wait) {
                // Nobody to draw for: stop (the caller finishes the recordings) and leave.
                Input::Gone => return Ok(()),
                Input::Idle => continue,
                Input::Ready => {}
            }
            let mut redraw = false;
            while event::poll(Duration::ZERO)? {
                match event::read()? {
                    Event::Key(k) if k.kind != KeyEventKind::Release => {
                        app.handle_key(k);
                        redraw = true;
                    }
                    Event::Resize(..) => {
                        term.autoresize()?;
                        redraw = true;
                    }
                    _ => {}
                }
            }
            // Answer keys at once (a keypress costs one extra frame at most).
            if redraw {
                break;
            }
        }
        if app.quit || signalled.load(Ordering::Relaxed) {
            return Ok(());
        }
    }
}
