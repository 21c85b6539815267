//! The Rerun layout of a run — entity paths, series styles, timelines — written to a
//! `RecordingStream`. One writer for both the live sink and the `.rrd` exporter, so a run
//! streamed live and the same run exported later look the same in the viewer.

use super::colors;
use crate::run::{Frame, Live, RunEnd, RunMeta, Snapshot, Steer};
use rerun::{
    BarChart, Color, Points2D, RecordingStream, Scalars, SeriesLines, TextDocument, TextLog,
    TimeColumn,
};
use std::collections::HashSet;

/// Sequence timeline: the step (chain) or event (gas) index, 1-based like `Frame::index`.
pub const STEP: &str = "step";
/// Duration timeline: simulated time (dimensionless units, shown as seconds).
pub const SIM_TIME: &str = "sim_time";

pub const SCENE: &str = "run/scene";
pub const EVENTS: &str = "run/events";

pub const CHAIN_ENERGY: &str = "chain/energy";
pub const CHAIN_DRIFT: &str = "chain/energy_drift";
pub const CHAIN_PULSE_GRAIN: &str = "chain/pulse/grain";
pub const CHAIN_PULSE_VMAX: &str = "chain/pulse/max_velocity";
pub const CHAIN_VELOCITY: &str = "chain/grains/velocity";
pub const CHAIN_DISPLACEMENT: &str = "chain/grains/displacement";
pub const CHAIN_MOMENTUM: &str = "chain/momentum";

pub const GAS_WALLS: &str = "gas/walls";
pub const GAS_E_DIS: &str = "gas/e_dis";
pub const GAS_GRAINS: &str = "gas/grains";
pub const GAS_PHASE: &str = "gas/phase";
pub const GAS_PROFILE: &str = "gas/profile";

/// Live numbers (`Simulation::live`) go to `{kind}/live/{name}`.
pub fn live_path(kind: &str, name: &str) -> String {
    format!("{kind}/live/{name}")
}

type Result<T> = std::result::Result<T, rerun::RecordingStreamError>;

/// One plotted series: an entity with `width` scalars per row.
struct Series {
    path: &'static str,
    names: &'static [&'static str],
    colors: &'static [[u8; 3]],
    values: Vec<f64>,
}

const RED: [u8; 3] = [220, 50, 40];
const ORANGE: [u8; 3] = [240, 150, 40];
const BLUE: [u8; 3] = [40, 100, 220];
const CYAN: [u8; 3] = [40, 180, 220];
const GREEN: [u8; 3] = [40, 160, 80];
const PURPLE: [u8; 3] = [140, 70, 180];

/// An empty series (shorthand for the tables below).
fn s(path: &'static str, names: &'static [&'static str], colors: &'static [[u8; 3]]) -> Series {
    Series {
        path,
        names,
        colors,
        values: Vec::new(),
    }
}

/// The time series a run of `kind` streams, styled, empty.
fn series_of(kind: &str) -> Vec<Series> {
    match kind {
        "chain" => chain_series(),
        "gas" => gas_series(),
        _ => Vec::new(),
    }
}

/// Entity paths of the per-frame series a run of `kind` ("chain", "gas") streams.
pub fn series_paths(kind: &str) -> Vec<&'static str> {
    series_of(kind).iter().map(|s| s.path).collect()
}

fn chain_series() -> Vec<Series> {
    vec![
        s(CHAIN_ENERGY, &["E"], &[GREEN]),
        s(CHAIN_DRIFT, &["(E − E₀)/|E₀|"], &[PURPLE]),
        s(CHAIN_PULSE_GRAIN, &["pulse grain"], &[RED]),
        s(CHAIN_PULSE_VMAX, &["max velocity"], &[ORANGE]),
    ]
}

fn gas_series() -> Vec<Series> {
    vec![
        s(
            GAS_WALLS,
            &[
                "injected (left)",
                "absorbed (left)",
                "injected (right)",
                "absorbed (right)",
            ],
            &[RED, ORANGE, BLUE, CYAN],
        ),
        s(GAS_E_DIS, &["dissipated"], &[PURPLE]),
    ]
}

/// Writes a run into a recording stream. Series are buffered and sent as columns
/// (`send_columns`): one chunk per entity per flush instead of one per sample.
pub struct Layout {
    rec: RecordingStream,
    kind: String,
    series: Vec<Series>,
    steps: Vec<i64>,
    times: Vec<f64>,
    e0: Option<f64>,
    styled: HashSet<String>,
    /// Length of the gas segment, for the profile's abscissa.
    extent: f64,
}

impl Layout {
    pub fn new(rec: RecordingStream) -> Self {
        Layout {
            rec,
            kind: String::new(),
            series: Vec::new(),
            steps: Vec::new(),
            times: Vec::new(),
            e0: None,
            styled: HashSet::new(),
            extent: 0.0,
        }
    }

    pub fn stream(&self) -> &RecordingStream {
        &self.rec
    }

    /// Samples buffered and not yet sent.
    pub fn pending(&self) -> usize {
        self.steps.len()
    }

    /// The scene (static, so it shows on every timeline) and the series styles.
    pub fn start(&mut self, meta: &RunMeta) -> Result<()> {
        self.kind = meta.kind.clone();
        self.series = series_of(&meta.kind);
        let doc = format!(
            "# {} ({} run, seed {}, grainline {})\n\n```toml\n{}```\n",
            meta.scene_name, meta.kind, meta.seed, meta.version, meta.scene_toml
        );
        self.rec.log_static(
            SCENE,
            &TextDocument::new(doc).with_media_type(rerun::MediaType::markdown()),
        )?;
        for s in &self.series {
            let colors = s.colors.iter().map(|c| Color::from_rgb(c[0], c[1], c[2]));
            self.rec.log_static(
                s.path,
                &SeriesLines::new()
                    .with_names(s.names.iter().copied())
                    .with_colors(colors)
                    .with_widths(std::iter::repeat_n(1.5f32, s.names.len())),
            )?;
        }
        Ok(())
    }

    /// Buffer one frame's values (sent at the next `flush_series`).
    pub fn push_frame(&mut self, frame: &Frame) {
        let vals: [f64; 4];
        let (a, b): (&[f64], &[f64]) = match frame {
            Frame::Chain(f) => {
                let e0 = *self.e0.get_or_insert(f.energy);
                let drift = if e0 != 0.0 {
                    (f.energy - e0) / e0.abs()
                } else {
                    f.energy - e0
                };
                vals = [f.energy, drift, f.pulse_grain as f64, f.max_velocity];
                (&vals, &[])
            }
            Frame::Gas(f) => {
                vals = [f.e_inj_left, f.e_abs_left, f.e_inj_right, f.e_abs_right];
                (&vals, std::slice::from_ref(&f.e_dis))
            }
        };
        if self.series.is_empty() {
            return;
        }
        self.steps.push(frame.index() as i64);
        self.times.push(frame.time());
        let mut it = a.iter().chain(b);
        for s in &mut self.series {
            s.values.extend(it.by_ref().take(s.names.len()));
        }
    }

    /// Send the buffered samples, one columnar chunk per series entity.
    pub fn flush_series(&mut self) -> Result<()> {
        let n = self.steps.len();
        if n == 0 {
            return Ok(());
        }
        let steps = TimeColumn::new_sequence(STEP, self.steps.drain(..));
        let times = TimeColumn::new_duration_secs(SIM_TIME, self.times.drain(..));
        for s in &mut self.series {
            let width = s.names.len();
            let columns =
                Scalars::new(s.values.drain(..)).columns(std::iter::repeat_n(width, n))?;
            self.rec
                .send_columns(s.path, [steps.clone(), times.clone()], columns)?;
        }
        Ok(())
    }

    fn at(&self, index: u64, t: f64) {
        self.rec.set_time_sequence(STEP, index as i64);
        self.rec.set_duration_secs(SIM_TIME, t);
    }

    /// The grains and the live numbers at one instant.
    pub fn snapshot(&mut self, snap: &Snapshot, live: &Live) -> Result<()> {
        self.picture(snap)?;
        self.live(snap.index, snap.t, live)
    }

    /// The grains: points coloured by velocity, momenta / temperature profile as bars.
    pub fn picture(&mut self, snap: &Snapshot) -> Result<()> {
        self.at(snap.index, snap.t);
        match self.kind.as_str() {
            "chain" => self.chain_picture(snap),
            "gas" => self.gas_picture(snap),
            _ => Ok(()),
        }
    }

    /// The live numbers, each its own series under `{kind}/live/`.
    pub fn live(&mut self, index: u64, t: f64, live: &Live) -> Result<()> {
        self.at(index, t);
        for (name, value) in live {
            let path = live_path(&self.kind, name);
            if self.styled.insert(path.clone()) {
                self.rec
                    .log_static(path.as_str(), &SeriesLines::new().with_names([*name]))?;
            }
            self.rec.log(path, &Scalars::single(*value))?;
        }
        Ok(())
    }

    fn chain_picture(&mut self, snap: &Snapshot) -> Result<()> {
        let vmax = colors::scale(&snap.velocities);
        let colors: Vec<Color> = snap
            .velocities
            .iter()
            .map(|v| colors::diverging(v / vmax))
            .collect();
        let radius = [rerun::Radius::new_ui_points(3.0)];
        let vel = snap
            .velocities
            .iter()
            .enumerate()
            .map(|(i, v)| (i as f32, *v as f32));
        self.rec.log(
            CHAIN_VELOCITY,
            &Points2D::new(vel)
                .with_colors(colors.iter().copied())
                .with_radii(radius),
        )?;
        let disp = snap
            .positions
            .iter()
            .enumerate()
            .map(|(i, x)| (i as f32, *x as f32));
        self.rec.log(
            CHAIN_DISPLACEMENT,
            &Points2D::new(disp).with_colors(colors).with_radii(radius),
        )?;
        // Unit masses (PHYSICS.md): the momentum of each grain is its velocity.
        self.rec.log(
            CHAIN_MOMENTUM,
            &BarChart::new(snap.velocities.clone())
                .with_color(Color::from_rgb(RED[0], RED[1], RED[2])),
        )
    }

    fn gas_picture(&mut self, snap: &Snapshot) -> Result<()> {
        let vmax = colors::scale(&snap.velocities);
        let colors: Vec<Color> = snap
            .velocities
            .iter()
            .map(|v| colors::sequential(v.abs() / vmax))
            .collect();
        let on_segment = snap.positions.iter().map(|x| (*x as f32, 0.0f32));
        self.rec.log(
            GAS_GRAINS,
            &Points2D::new(on_segment)
                .with_colors(colors.iter().copied())
                .with_radii([rerun::Radius::new_ui_points(3.0)]),
        )?;
        let phase = snap
            .positions
            .iter()
            .zip(&snap.velocities)
            .map(|(x, v)| (*x as f32, *v as f32));
        self.rec.log(
            GAS_PHASE,
            &Points2D::new(phase)
                .with_colors(colors)
                .with_radii([rerun::Radius::new_ui_points(2.0)]),
        )?;
        if !snap.profile.is_empty() {
            if snap.extent > 0.0 {
                self.extent = snap.extent;
            }
            let bins = snap.profile.len();
            let width = if self.extent > 0.0 {
                self.extent / bins as f64
            } else {
                1.0
            };
            let centres: Vec<f64> = (0..bins).map(|i| (i as f64 + 0.5) * width).collect();
            self.rec.log(
                GAS_PROFILE,
                &BarChart::new(snap.profile.clone())
                    .with_abscissa(centres)
                    .with_widths([width as f32])
                    .with_color(Color::from_rgb(ORANGE[0], ORANGE[1], ORANGE[2])),
            )?;
        }
        Ok(())
    }

    /// A parameter change, as a log line on the timelines.
    pub fn steer(&mut self, index: u64, t: f64, change: &Steer) -> Result<()> {
        self.note(index, t, &format!("changed: {}", change.describe()))
    }

    pub fn note(&mut self, index: u64, t: f64, text: &str) -> Result<()> {
        self.at(index, t);
        self.rec.log(EVENTS, &TextLog::new(text.to_string()))
    }

    /// Flush everything, then log how the run ended.
    pub fn end(&mut self, end: &RunEnd) -> Result<()> {
        self.flush_series()?;
        let why = match &end.reason {
            crate::run::EndReason::Finished => "finished".to_string(),
            crate::run::EndReason::Interrupted => "interrupted".to_string(),
            crate::run::EndReason::Unstable(m) => format!("unstable: {m}"),
        };
        let text = format!(
            "run {why} at {STEP} {} (t = {}, {:.2} s wall)",
            end.index, end.t, end.wall_s
        );
        self.note(end.index, end.t, &text)
    }
}
