//! The App: which screen is showing (a mode enum), the runs and recordings behind it, and
//! starting and stopping runs. What each key does is in `app/keys.rs`; drawing in `view.rs`;
//! the terminal loop in `term.rs`.

mod keys;

use super::form::Form;
use super::live::{LiveRun, SimFactory, SinkFactory};
use super::picker::Picker;
use super::replay::{FrameSource, Replay};
use super::speed::Speed;
use super::theme::Theme;
use crate::run::RunEnd;
use crate::scene::Loaded;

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
}
