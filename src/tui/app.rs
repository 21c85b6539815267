//! The App: which screen is showing (a mode enum), the runs and recordings behind it, and
//! what each key does there. Drawing is in `view.rs`; the terminal loop in `term.rs`.

use super::form::Form;
use super::live::{LiveRun, SimFactory, SinkFactory};
use super::picker::Picker;
use super::replay::{FrameSource, PLAY_SPEEDS, Replay};
use super::speed::Speed;
use super::theme::Theme;
use crate::run::{Command, RunEnd};
use crate::scene::Loaded;
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// Opens a recording for replay (the MCAP reader; absent until it is given).
pub type OpenRecording = Box<dyn Fn(&str) -> Result<Box<dyn FrameSource>, String>>;

/// What the App needs from the outside world, injectable for tests.
pub struct Hooks {
    pub build: SimFactory,
    pub sinks: SinkFactory,
    pub open_recording: Option<OpenRecording>,
    /// Warnings the sink factory leaves for the screen (e.g. no Rerun viewer here: the run
    /// goes on without the stream); shown in the footer once a run has started.
    pub notices: Notices,
    /// Every recording the sink factory made, in order (the latest is the current run's).
    pub recordings: Recordings,
}

/// Shared between the App and whoever builds its sinks.
pub type Notices = std::sync::Arc<std::sync::Mutex<Vec<String>>>;
/// The recordings made by the runs of one TUI session.
pub type Recordings = std::sync::Arc<std::sync::Mutex<Vec<crate::record::RecordingHealth>>>;

impl Default for Hooks {
    fn default() -> Self {
        Hooks {
            build: super::live::default_build(),
            sinks: Box::new(|_| Ok(Vec::new())),
            open_recording: None,
            notices: Notices::default(),
            recordings: Recordings::default(),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    Picker,
    Form,
    Live,
    Replay,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PromptKind {
    OpenPath,
    Steer,
    Jump,
    FormSet,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Prompt {
    pub kind: PromptKind,
    pub text: String,
}

pub struct App {
    pub mode: Mode,
    pub theme: Theme,
    pub hooks: Hooks,
    pub picker: Picker,
    pub form: Option<Form>,
    /// Where Esc in the form goes back to.
    form_from: Mode,
    pub live: Option<LiveRun>,
    pub replay: Option<Replay>,
    /// Esc from a run or replay goes back here (None = quit).
    pub back: Option<Mode>,
    pub help: bool,
    pub prompt: Option<Prompt>,
    /// The last thing worth telling (error or confirmation).
    pub message: Option<(String, bool)>,
    pub quit: bool,
    /// How every run started here ended, in order.
    pub ends: Vec<RunEnd>,
    /// The speed runs start with (`--pace`; kept by a restart; changed by `+`/`-`/`m`/`:`).
    pub speed: Speed,
    /// What `m` goes back to from "max".
    pub(super) before_max: Speed,
    /// The `:` prompt text behind a change being checked (its errors quote it).
    pub(super) typed: Option<String>,
    /// Above the `o` prompt: the newest recordings, or what Tab matched.
    pub listing: Option<String>,
}

impl App {
    fn with(mode: Mode, hooks: Hooks, theme: Theme) -> Self {
        App {
            mode,
            theme,
            hooks,
            picker: Picker::from_presets(),
            form: None,
            form_from: Mode::Picker,
            live: None,
            replay: None,
            back: Some(Mode::Picker),
            help: false,
            prompt: None,
            message: None,
            quit: false,
            ends: Vec::new(),
            speed: Speed::Auto,
            before_max: Speed::Auto,
            typed: None,
            listing: None,
        }
    }

    pub fn picker(hooks: Hooks, theme: Theme) -> Self {
        App::with(Mode::Picker, hooks, theme)
    }

    /// Straight into a run (`grainline run SCENE`): Esc quits instead of going to the picker.
    pub fn live(loaded: Loaded, hooks: Hooks, theme: Theme, speed: Speed) -> Result<Self, String> {
        let mut app = App::with(Mode::Live, hooks, theme);
        app.back = None;
        app.speed = speed;
        app.start(loaded)?;
        Ok(app)
    }

    pub fn replay(
        source: Box<dyn FrameSource>,
        hooks: Hooks,
        theme: Theme,
    ) -> Result<Self, String> {
        let mut app = App::with(Mode::Replay, hooks, theme);
        app.back = None;
        app.replay = Some(Replay::new(source)?);
        Ok(app)
    }

    pub(super) fn say(&mut self, msg: impl Into<String>, error: bool) {
        self.message = Some((msg.into(), error));
    }

    /// Start (or restart) a run; the previous one is stopped and its recording finished.
    pub fn start(&mut self, loaded: Loaded) -> Result<(), String> {
        self.stop_run();
        let lock = |r: &Recordings| r.lock().unwrap_or_else(|e| e.into_inner()).clone();
        let before = lock(&self.hooks.recordings).len();
        let mut run = LiveRun::start(loaded, self.speed, &self.hooks.build, &mut self.hooks.sinks)?;
        let made = lock(&self.hooks.recordings);
        let new = (made.len() > before)
            .then(|| made.last().cloned())
            .flatten();
        let said = new.as_ref().map(|h| {
            let again = if made.len() > 1 {
                format!(" ({} this session)", made.len())
            } else {
                String::new()
            };
            format!(
                "new recording {}{again}: every start and r make a new file; R pauses it",
                h.path.display()
            )
        });
        if let Some(h) = new {
            run.watch(h);
        }
        self.live = Some(run);
        self.mode = Mode::Live;
        let notes: Vec<String> = self
            .hooks
            .notices
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .drain(..)
            .collect();
        if !notes.is_empty() {
            self.say(notes.join("; "), true);
        } else if let Some(m) = said {
            self.say(m, false);
        }
        Ok(())
    }

    fn stop_run(&mut self) {
        if let Some(mut run) = self.live.take()
            && let Some(end) = run.stop()
        {
            self.ends.push(end);
        }
    }

    /// Called once per drawn frame: copy the run's status, advance playback.
    pub fn tick(&mut self, dt: f64) {
        if let Some(run) = &mut self.live {
            run.poll();
        }
        if let Some(r) = &mut self.replay {
            r.advance(dt);
            r.refresh();
        }
    }

    /// Stop everything (on quit, SIGTERM): recordings are finished before this returns.
    pub fn shutdown(&mut self) {
        self.stop_run();
    }

    pub fn handle_key(&mut self, key: KeyEvent) {
        if key.modifiers.contains(KeyModifiers::CONTROL) && key.code == KeyCode::Char('c') {
            self.quit = true;
            return;
        }
        if self.prompt.is_some() {
            return self.prompt_key(key);
        }
        let typing =
            self.mode == Mode::Form && self.form.as_ref().is_some_and(|f| f.editing.is_some());
        if !typing {
            match key.code {
                KeyCode::Char('?') => return self.help = !self.help,
                KeyCode::Esc if self.help => return self.help = false,
                KeyCode::Char('q') => return self.quit = true,
                _ => {}
            }
        }
        self.message = None;
        match self.mode {
            Mode::Picker => self.picker_key(key),
            Mode::Form => self.form_key(key),
            Mode::Live => self.live_key(key),
            Mode::Replay => self.replay_key(key),
        }
    }

    fn go_back(&mut self) {
        match self.back {
            Some(m) => {
                self.stop_run();
                self.replay = None;
                self.mode = m;
            }
            None => self.quit = true,
        }
    }

    fn picker_key(&mut self, key: KeyEvent) {
        match key.code {
            KeyCode::Up | KeyCode::Char('k') => self.picker.move_by(-1),
            KeyCode::Down | KeyCode::Char('j') => self.picker.move_by(1),
            KeyCode::PageUp => self.picker.move_by(-10),
            KeyCode::PageDown => self.picker.move_by(10),
            KeyCode::Tab
            | KeyCode::Left
            | KeyCode::Right
            | KeyCode::Char('h')
            | KeyCode::Char('l') => self.picker.switch_group(),
            KeyCode::Enter | KeyCode::Char('e') => {
                let Some(entry) = self.picker.current() else {
                    return;
                };
                match entry.loaded.clone() {
                    Ok(l) if key.code == KeyCode::Enter => {
                        if let Err(e) = self.start(l) {
                            self.say(e, true);
                        }
                    }
                    Ok(l) => {
                        self.form = Some(Form::new(l));
                        self.form_from = Mode::Picker;
                        self.mode = Mode::Form;
                    }
                    Err(e) => self.say(e, true),
                }
            }
            KeyCode::Char('o') => {
                self.prompt = Some(Prompt {
                    kind: PromptKind::OpenPath,
                    text: String::new(),
                });
                self.listing = Some(super::complete::listing());
            }
            KeyCode::Esc => self.quit = true,
            _ => {}
        }
    }

    fn form_key(&mut self, key: KeyEvent) {
        let Some(form) = &mut self.form else { return };
        if form.confirm_discard {
            form.confirm_discard = false;
            if key.code == KeyCode::Char('y') {
                self.mode = self.form_from;
            }
            return;
        }
        if let Some(text) = &mut form.editing {
            match key.code {
                KeyCode::Enter => form.commit(),
                KeyCode::Esc => form.editing = None,
                KeyCode::Backspace => {
                    text.pop();
                }
                KeyCode::Char(c) => text.push(c),
                _ => {}
            }
            return;
        }
        match key.code {
            KeyCode::Up | KeyCode::Char('k') => form.move_by(-1),
            KeyCode::Down | KeyCode::Char('j') => form.move_by(1),
            KeyCode::PageUp => form.move_by(-10),
            KeyCode::PageDown => form.move_by(10),
            KeyCode::Enter => form.begin_edit(),
            KeyCode::Char(':') => {
                self.prompt = Some(Prompt {
                    kind: PromptKind::FormSet,
                    text: String::new(),
                })
            }
            KeyCode::Char('r') | KeyCode::Char('s') => {
                let loaded = form.current.clone();
                if let Err(e) = self.start(loaded) {
                    self.say(e, true);
                }
            }
            KeyCode::Esc if form.dirty() => form.confirm_discard = true,
            KeyCode::Esc => self.mode = self.form_from,
            _ => {}
        }
    }

    fn live_key(&mut self, key: KeyEvent) {
        let ended = self.not_steerable();
        let Some(run) = &mut self.live else {
            return self.go_back();
        };
        let paused = run.state.status.paused;
        match key.code {
            KeyCode::Char(' ')
            | KeyCode::Char('p')
            | KeyCode::Char('s')
            | KeyCode::Char('S')
            | KeyCode::Right
            | KeyCode::Char('l')
                if ended.is_some() =>
            {
                self.say(ended.unwrap_or_default(), true)
            }
            KeyCode::Char(' ') | KeyCode::Char('p') => run.send(if paused {
                Command::Resume
            } else {
                Command::Pause
            }),
            KeyCode::Char('s') | KeyCode::Right | KeyCode::Char('l') => run.send(Command::Step(1)),
            KeyCode::Char('S') => run.send(Command::Step(100)),
            KeyCode::Char('+') | KeyCode::Char('=') | KeyCode::Up | KeyCode::Char('k') => {
                self.scale_speed(true)
            }
            KeyCode::Char('-') | KeyCode::Down | KeyCode::Char('j') => self.scale_speed(false),
            KeyCode::Char('m') => self.toggle_max(),
            KeyCode::Char('[') => self.scale_wall(0, 1.0 / 1.1),
            KeyCode::Char(']') => self.scale_wall(0, 1.1),
            KeyCode::Char('{') => self.scale_wall(1, 1.0 / 1.1),
            KeyCode::Char('}') => self.scale_wall(1, 1.1),
            KeyCode::Char('g') => self.scale_gamma(0.5),
            KeyCode::Char('G') => self.scale_gamma(2.0),
            KeyCode::Char(':') => {
                self.prompt = Some(Prompt {
                    kind: PromptKind::Steer,
                    text: String::new(),
                })
            }
            KeyCode::Char('R') => self.toggle_recording(),
            KeyCode::Char('r') => {
                let loaded = run.state.loaded.clone();
                if let Err(e) = self.start(loaded) {
                    self.say(e, true);
                }
            }
            KeyCode::Char('e') => {
                self.form = Some(Form::new(run.state.loaded.clone()));
                self.form_from = Mode::Live;
                self.mode = Mode::Form;
            }
            KeyCode::Esc => self.go_back(),
            _ => {}
        }
    }

    fn replay_key(&mut self, key: KeyEvent) {
        let Some(r) = &mut self.replay else {
            return self.go_back();
        };
        match key.code {
            KeyCode::Char(' ') | KeyCode::Char('p') => r.playing = !r.playing && r.pos < r.last(),
            KeyCode::Right | KeyCode::Char('l') => r.step(1),
            KeyCode::Left | KeyCode::Char('h') => r.step(-1),
            KeyCode::Char(']') | KeyCode::PageDown => r.step(100),
            KeyCode::Char('[') | KeyCode::PageUp => r.step(-100),
            KeyCode::Home | KeyCode::Char('g') => r.seek(0),
            KeyCode::End | KeyCode::Char('G') => r.seek(usize::MAX),
            KeyCode::Char('+') | KeyCode::Char('=') => {
                r.speed = (r.speed + 1).min(PLAY_SPEEDS.len() - 1)
            }
            KeyCode::Char('-') => r.speed = r.speed.saturating_sub(1),
            KeyCode::Char(':') => {
                self.prompt = Some(Prompt {
                    kind: PromptKind::Jump,
                    text: String::new(),
                })
            }
            KeyCode::Esc => self.go_back(),
            _ => {}
        }
        if let Some(r) = &mut self.replay {
            r.refresh();
        }
    }

    fn prompt_key(&mut self, key: KeyEvent) {
        let Some(p) = &mut self.prompt else { return };
        match key.code {
            KeyCode::Tab if p.kind == PromptKind::OpenPath => {
                let (text, matches) = super::complete::complete(&p.text);
                p.text = text;
                self.listing = match matches.len() {
                    0 => Some("nothing there matches (folders, .toml, .mcap)".into()),
                    1 => None,
                    n => Some(format!("{n} match: {}", matches.join("  "))),
                };
            }
            KeyCode::Esc => {
                self.prompt = None;
                self.listing = None;
            }
            KeyCode::Backspace => {
                p.text.pop();
            }
            KeyCode::Char(c) => p.text.push(c),
            KeyCode::Enter => {
                let p = self.prompt.take().expect("prompt is open");
                self.message = None;
                self.listing = None;
                self.run_prompt(p);
            }
            _ => {}
        }
    }

    fn run_prompt(&mut self, p: Prompt) {
        let text = p.text.trim().to_string();
        match p.kind {
            PromptKind::OpenPath if text.ends_with(".mcap") => {
                let opened = match &self.hooks.open_recording {
                    Some(open) => open(&text).and_then(Replay::new),
                    None => Err("replay is not available in this build".into()),
                };
                match opened {
                    Ok(r) => {
                        self.replay = Some(r);
                        self.back = Some(Mode::Picker);
                        self.mode = Mode::Replay;
                    }
                    Err(e) => self.say(e, true),
                }
            }
            PromptKind::OpenPath => {
                if let Err(e) = self.picker.open(&text) {
                    self.say(e, true);
                }
            }
            PromptKind::Steer => self.steer_text(&text),
            PromptKind::FormSet => {
                // `pace=` is no scene key: it sets how fast the run will go.
                let pace = text
                    .split_once('=')
                    .filter(|(k, _)| k.trim().eq_ignore_ascii_case("pace"));
                if let Some((_, v)) = pace {
                    match super::speed::parse_pace(v) {
                        Ok(s) => {
                            self.speed = s;
                            self.before_max = s;
                            self.say(format!("runs start at {}", s.label("steps")), false);
                        }
                        Err(e) => self.say(e, true),
                    }
                } else if let Some(f) = &mut self.form {
                    f.assign(&text);
                }
            }
            PromptKind::Jump => {
                if let Some(Err(e)) = self.replay.as_mut().map(|r| r.jump(&text)) {
                    self.say(e, true);
                }
                if let Some(r) = &mut self.replay {
                    r.refresh();
                }
            }
        }
    }
}
