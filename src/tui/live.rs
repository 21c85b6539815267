//! A run started from the TUI: the controller on its own thread (the UI only sends Commands
//! and copies the latest Status, so it never holds the simulation up), and the view's state —
//! that Status plus the whole-run histories the sparklines draw.

use super::series::History;
use super::speed::Speed;
use crate::run::{
    Command, Controller, RunEnd, RunMeta, Simulation, SinkRole, Status, Steer, engines,
};
use crate::scene::{Loaded, Scene};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Sender, channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Instant;

/// Builds the simulation for a scene (the engines; a mock in tests).
pub type SimFactory = Box<dyn Fn(&Scene) -> Result<Box<dyn Simulation>, String>>;
/// The sinks of one run (recording, streams); called again for every restart.
pub type SinkFactory =
    Box<dyn FnMut(&Loaded) -> Result<Vec<(Box<dyn crate::run::Sink>, SinkRole)>, String>>;

/// The facts every recording carries, from the resolved scene.
pub fn meta_for(scene: &Scene) -> RunMeta {
    RunMeta::for_scene(scene)
}

const HISTORY: usize = 2048;
/// A running run's numbers and charts take a new Status this often (3 a second: numbers that
/// change faster cannot be read, and every change is bytes to the terminal, which matters
/// over SSH: a chain view at 80x24 stays under 2.5 kB/s); a paused or ended run, or a new
/// problem, is taken at once. Keys are still answered at the frame rate.
const REFRESH: std::time::Duration = std::time::Duration::from_millis(333);

/// What a live view draws: the latest Status and the histories built from it.
#[derive(Clone, Debug)]
pub struct LiveState {
    pub loaded: Loaded,
    pub status: Status,
    /// Chain: pulse grain (1-based) vs time.
    pub pulse: History,
    /// Gas: heat rates at the hot and cold walls, dissipation rate.
    pub q_hot: History,
    pub q_cold: History,
    pub dis_rate: History,
    /// Current steerable values (gas), as last sent.
    pub walls: Option<(f64, f64)>,
    pub gamma: Option<f64>,
    /// The pace or cap in force (never `Speed::Auto`).
    pub speed: Speed,
    /// Drawn from a recording: no throughput or speed cap to show.
    pub replay: bool,
    /// Changes sent this run, newest last (shown, and recorded by the controller's sinks).
    pub changes: Vec<String>,
    prev: Option<(f64, [f64; 3])>,
    /// Simulated time per wall second as measured: a wall instant and simulated time, and
    /// the rate over the last half second or more.
    wall_mark: Option<(Instant, f64)>,
    sim_rate: Option<f64>,
}

impl LiveState {
    pub fn new(loaded: Loaded) -> Self {
        let gas = loaded.scene.gas().map(|g| g.gas.clone());
        LiveState {
            walls: gas
                .as_ref()
                .and_then(|g| g.walls.map(|w| (w.t_left, w.t_right))),
            gamma: gas.as_ref().and_then(|g| g.dissipation.map(|d| d.gamma)),
            loaded,
            status: Status::default(),
            pulse: History::new(HISTORY),
            q_hot: History::of_averages(HISTORY),
            q_cold: History::of_averages(HISTORY),
            dis_rate: History::of_averages(HISTORY),
            speed: Speed::Max,
            replay: false,
            changes: Vec::new(),
            prev: None,
            wall_mark: None,
            sim_rate: None,
        }
    }

    /// Simulated time per wall second, measured over the last half second or more.
    pub fn sim_per_s(&self) -> Option<f64> {
        self.sim_rate
    }

    fn measure(&mut self, t: f64) {
        let now = Instant::now();
        match self.wall_mark {
            Some((_, t0)) if t < t0 => self.wall_mark = Some((now, t)),
            Some((w, t0)) => {
                let dt = now.duration_since(w).as_secs_f64();
                if dt >= 0.5 {
                    self.sim_rate = Some((t - t0) / dt);
                    self.wall_mark = Some((now, t));
                }
            }
            None => self.wall_mark = Some((now, t)),
        }
    }

    pub fn is_chain(&self) -> bool {
        self.loaded.scene.chain().is_some()
    }

    /// A live number by name, if the engine provides it.
    pub fn live(&self, name: &str) -> Option<f64> {
        self.status
            .live
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, v)| *v)
            .filter(|v| !v.is_nan())
    }

    /// Cumulative wall energy `kind` ("inj" or "abs") at the hot or cold wall: the engine's
    /// hot/cold names, else its left/right ones mapped by the wall temperatures.
    pub fn wall_energy(&self, kind: &str, hot: bool) -> Option<f64> {
        let hc = if hot { "hot" } else { "cold" };
        let left_hot = self.walls.is_none_or(|(l, r)| l >= r);
        let side = if hot == left_hot { "left" } else { "right" };
        let find = |name: String| {
            let v = self.status.live.iter().find(|(n, _)| *n == name);
            v.map(|(_, v)| *v)
        };
        find(format!("e_{kind}_{hc}"))
            .or_else(|| find(format!("e_{kind}_{side}")))
            .filter(|v| !v.is_nan())
    }

    /// The pulse grain, 1-based: the engine's (0-based) `pulse_grain` + 1, else the fastest grain of the snapshot.
    pub fn pulse_grain(&self) -> Option<f64> {
        self.live("pulse_grain").map(|p| p + 1.0).or_else(|| {
            let v = &self.status.snapshot.velocities;
            let (i, _) = v
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))?;
            // A decimated snapshot: entry i is the run of grains from i·N/m.
            let n = (self.status.snapshot.extent as usize).max(v.len());
            Some((i * n / v.len()) as f64 + 1.0)
        })
    }

    /// Take a new Status and extend the histories (only when simulated time moved).
    pub fn absorb(&mut self, status: Status) {
        let moved = status.t > self.status.t || self.pulse.is_empty() && self.q_hot.is_empty();
        self.status = status;
        if !self.replay {
            self.measure(self.status.t);
        }
        if !moved {
            return;
        }
        let t = self.status.t;
        if self.is_chain() {
            if let Some(p) = self.pulse_grain() {
                self.pulse.push(t, p);
            }
            return;
        }
        // Cumulative heat into the gas at the hot wall, out of it at the cold wall.
        let cum = [
            self.wall_energy("inj", true)
                .zip(self.wall_energy("abs", true))
                .map(|(i, a)| i - a),
            self.wall_energy("abs", false)
                .zip(self.wall_energy("inj", false))
                .map(|(a, i)| a - i),
            self.live("e_dis"),
        ];
        // A replay never makes rates from ledger differences (they come from the engine).
        let derived = match (self.prev, cum) {
            (Some((t0, c0)), [Some(h), Some(c), Some(d)]) if t > t0 && !self.replay => {
                let dt = t - t0;
                Some([(h - c0[0]) / dt, (c - c0[1]) / dt, (d - c0[2]) / dt])
            }
            _ => None,
        };
        if let [Some(h), Some(c), Some(d)] = cum {
            self.prev = Some((t, [h, c, d]));
        }
        if let Some(v) = self.live("q_hot").or(derived.map(|d| d[0])) {
            self.q_hot.push(t, v);
        }
        if let Some(v) = self.live("q_cold").or(derived.map(|d| d[1])) {
            self.q_cold.push(t, v);
        }
        if let Some(v) = self.live("dissipation_rate").or(derived.map(|d| d[2])) {
            self.dis_rate.push(t, v);
        }
    }
}

/// What the footer says about a run's recording (refreshed about once a second).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RecLine {
    pub path: String,
    pub bytes: u64,
    /// Free space on its disk and the reserve the recording stops at.
    pub space: Option<crate::record::space::Space>,
    /// Stopped or failed (the sink's message).
    pub error: Option<String>,
}

/// A running (or finished) controller thread and the view of it.
pub struct LiveRun {
    pub state: LiveState,
    /// This run's recording (None: not recorded).
    pub rec: Option<RecLine>,
    health: Option<crate::record::RecordingHealth>,
    rec_at: Option<Instant>,
    absorbed_at: Option<Instant>,
    tx: Sender<Command>,
    shared: Arc<Mutex<Status>>,
    stop: Arc<AtomicBool>,
    handle: Option<JoinHandle<RunEnd>>,
    pub end: Option<RunEnd>,
    /// The simulation thread panicked: its message.
    pub crashed: Option<String>,
}

impl LiveRun {
    /// Build the simulation and its sinks and start stepping on a new thread.
    /// `speed` is put in force before the first step (`Speed::Auto` = the scene's pace).
    pub fn start(
        loaded: Loaded,
        speed: Speed,
        build: &SimFactory,
        sinks: &mut SinkFactory,
    ) -> Result<Self, String> {
        let speed = speed.resolve(&loaded.scene);
        let sim = build(&loaded.scene)?;
        let mut ctl = Controller::new(sim, meta_for(&loaded.scene));
        for (sink, role) in sinks(&loaded)? {
            ctl.add_sink(sink, role);
        }
        let (tx, rx) = channel();
        // Queued before the thread starts: read before its first step.
        for c in speed.commands() {
            let _ = tx.send(c);
        }
        let shared = Arc::new(Mutex::new(Status::default()));
        let stop = ctl.stop.clone();
        let st = shared.clone();
        let handle = std::thread::Builder::new()
            .name("simulation".into())
            .spawn(move || ctl.run(Some(rx), Some(st)))
            .map_err(|e| format!("cannot start the simulation thread: {e}"))?;
        let mut state = LiveState::new(loaded);
        state.speed = speed;
        Ok(LiveRun {
            state,
            rec: None,
            health: None,
            rec_at: None,
            absorbed_at: None,
            tx,
            shared,
            stop,
            handle: Some(handle),
            end: None,
            crashed: None,
        })
    }

    /// A view with no thread behind it (screen tests; a run whose thread is gone).
    pub fn detached(state: LiveState) -> Self {
        let (tx, _) = channel();
        let shared = Arc::new(Mutex::new(state.status.clone()));
        LiveRun {
            state,
            rec: None,
            health: None,
            rec_at: None,
            absorbed_at: None,
            tx,
            shared,
            stop: Arc::new(AtomicBool::new(false)),
            handle: None,
            end: None,
            crashed: None,
        }
    }

    pub fn running(&self) -> bool {
        self.handle.is_some()
    }

    /// Copy the latest Status (a short lock; the controller never waits on us) and reap the
    /// thread once it has ended.
    pub fn poll(&mut self) {
        let due = self.absorbed_at.is_none_or(|t| t.elapsed() >= REFRESH);
        let now = due || {
            let s = self.shared.lock().unwrap_or_else(|e| e.into_inner());
            let mine = &self.state.status;
            s.paused
                || s.paused != mine.paused
                || s.end.is_some()
                || s.sink_errors.len() != mine.sink_errors.len()
        };
        if now {
            self.absorb_latest();
            self.absorbed_at = Some(Instant::now());
        }
        self.refresh_rec(false);
        if self.handle.as_ref().is_some_and(|h| h.is_finished()) {
            self.join();
        }
    }

    fn join(&mut self) {
        if let Some(h) = self.handle.take() {
            match h.join() {
                Ok(end) => self.end = Some(end),
                Err(p) => {
                    let msg = p
                        .downcast_ref::<String>()
                        .cloned()
                        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                        .unwrap_or_else(|| "unknown panic".into());
                    self.crashed = Some(msg);
                }
            }
            self.absorb_latest();
        }
    }

    /// Follow this recording in the footer.
    pub fn watch(&mut self, health: crate::record::RecordingHealth) {
        self.health = Some(health);
        self.refresh_rec(true);
    }

    /// The recording's size and its disk's free space, at most once a second.
    fn refresh_rec(&mut self, now: bool) {
        let Some(h) = &self.health else { return };
        if !now && self.rec_at.is_some_and(|t| t.elapsed().as_secs_f64() < 1.0) {
            return;
        }
        self.rec_at = Some(Instant::now());
        let space = h
            .space()
            .or_else(|| crate::record::space::Space::of(&h.path));
        self.rec = Some(RecLine {
            path: h.path.display().to_string(),
            bytes: h.bytes(),
            space,
            error: h.error(),
        });
    }

    /// Takes in the controller's latest Status.
    fn absorb_latest(&mut self) {
        let status = self
            .shared
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone();
        self.state.absorb(status);
    }

    pub fn send(&mut self, cmd: Command) {
        match &cmd {
            Command::Steer(s) => {
                match s {
                    Steer::WallTemperatures { t_left, t_right } => {
                        self.state.walls = Some((*t_left, *t_right))
                    }
                    Steer::Gamma(g) => self.state.gamma = Some(*g),
                }
                self.state.changes.push(format!(
                    "t = {}: {}",
                    super::series::num(self.state.status.t),
                    s.describe()
                ));
            }
            Command::Record(on) => self.state.changes.push(format!(
                "t = {}: recording {}",
                super::series::num(self.state.status.t),
                if *on { "on" } else { "off" }
            )),
            _ => {}
        }
        // A finished run has dropped its receiver; nothing to tell it.
        let _ = self.tx.send(cmd);
    }

    /// Stop the run (recordings are finished by the controller) and wait for the thread.
    pub fn stop(&mut self) -> Option<RunEnd> {
        let _ = self.tx.send(Command::Stop);
        self.stop.store(true, Ordering::Relaxed);
        self.join();
        self.refresh_rec(true);
        self.end.clone()
    }
}

impl Drop for LiveRun {
    fn drop(&mut self) {
        if self.handle.is_some() {
            self.stop();
        }
    }
}

/// The engines, and no sinks: what a bare picker run uses until a recording sink is given.
pub fn default_build() -> SimFactory {
    Box::new(|scene| engines::build(scene).map_err(|e| e.to_string()))
}
