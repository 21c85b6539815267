//! Chain runs of the reproduction: the scene of one configuration (sonic vacuum, constant
//! precompression, gravity), its BCA speed, and running it (or saying why it cannot run).

use super::common::{drive, num, pairs};
use crate::physics::bca;
use crate::scene::{self, Scene};

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Config {
    Sonic,
    Precompressed(f64),
    Gravity(f64),
}

#[derive(Clone, Debug)]
pub struct ChainSpec {
    pub grains: usize,
    pub b: f64,
    pub config: Config,
    pub dt: f64,
    pub t_end: f64,
    pub snapshots: Vec<f64>,
}

/// What one chain run gave.
#[derive(Clone, Debug, Default)]
pub struct ChainResult {
    pub pulse_speed: f64,
    pub energy_drift: f64,
    pub max_energy_drift: f64,
    pub steps: f64,
    /// (grain, arrival time), 0-based grains that the pulse reached.
    pub arrivals: Vec<(usize, f64)>,
    /// (window centre grain, speed), under gravity.
    pub local_speeds: Vec<(f64, f64)>,
    /// (t, momenta) per snapshot.
    pub snapshots: Vec<(f64, Vec<f64>)>,
    pub fit_window: (f64, f64),
}

/// F'(d) = (3/2) d^{1/2} + 6 B̃ d^5: the linear stiffness about an overlap d.
pub fn stiffness(b: f64, d: f64) -> f64 {
    1.5 * d.sqrt() + 6.0 * b * d.powi(5)
}

impl ChainSpec {
    /// A chain long enough in time for the pulse to cross `grains` at the BCA speed, with
    /// 30% slack (the first grains are slower while the pulse forms).
    pub fn new(grains: usize, b: f64, config: Config, dt: f64) -> ChainSpec {
        let mut s = ChainSpec {
            grains,
            b,
            config,
            dt,
            t_end: 0.0,
            snapshots: Vec::new(),
        };
        s.t_end = 1.3 * s.bca_crossing_time() + 5.0;
        s
    }

    /// BCA pulse speed (sonic, precompressed) or the mean BCA speed over the column (gravity).
    pub fn bca_speed(&self) -> f64 {
        match self.config {
            Config::Sonic => bca::sonic(self.b).speed,
            Config::Precompressed(d) => bca::precompressed(self.b, d).speed,
            Config::Gravity(_) => self.grains as f64 / self.bca_crossing_time(),
        }
    }

    pub fn bca_crossing_time(&self) -> f64 {
        match self.config {
            Config::Gravity(g) => bca::gravity(self.b, g, self.grains).total_time,
            _ => self.grains as f64 / self.bca_speed(),
        }
    }

    pub fn scene(&self) -> Result<Scene, String> {
        let effect = match self.config {
            Config::Sonic => String::new(),
            Config::Precompressed(d) => format!("[effects.precompression]\ndelta = {d:?}\n\n"),
            Config::Gravity(g) => format!("[effects.gravity]\ng = {g:?}\n\n"),
        };
        let snaps: Vec<String> = self.snapshots.iter().map(|t| format!("{t:?}")).collect();
        let text = format!(
            "kind = \"chain\"\nname = \"thesis-chain\"\n\n[chain]\ngrains = {}\nb = {:?}\n\n\
             {effect}[integrator]\nmethod = \"gear6\"\ndt = {:?}\n\n[run]\nt_end = {:?}\n\n\
             [observe]\nsnapshots = [{}]\n",
            self.grains,
            self.b,
            self.dt,
            self.t_end,
            snaps.join(", ")
        );
        scene::from_text(&text, "<thesis>", "thesis-chain", &[])
            .map(|l| l.scene)
            .map_err(|e| e.to_string())
    }

    pub fn run(&self) -> Result<ChainResult, String> {
        let d = drive(&self.scene()?, None)?;
        let s = &d.summary;
        let arrivals = s
            .get("arrival_times")
            .and_then(|a| a.as_array())
            .map(|a| {
                a.iter()
                    .enumerate()
                    .filter_map(|(k, t)| t.as_f64().map(|t| (k, t)))
                    .collect()
            })
            .unwrap_or_default();
        let snapshots = s
            .get("snapshots")
            .and_then(|a| a.as_array())
            .map(|a| {
                a.iter()
                    .filter_map(|p| {
                        let p = p.as_array()?;
                        let t = p.first()?.as_f64()?;
                        let m = p
                            .get(1)?
                            .as_array()?
                            .iter()
                            .map(|x| x.as_f64().unwrap_or(f64::NAN))
                            .collect();
                        Some((t, m))
                    })
                    .collect()
            })
            .unwrap_or_default();
        let fw = pairs(
            &serde_json::json!({"w": [s.get("fit_window").cloned()]}),
            "w",
        );
        Ok(ChainResult {
            pulse_speed: num(s, "pulse_speed"),
            energy_drift: num(s, "energy_drift"),
            max_energy_drift: num(s, "max_energy_drift"),
            steps: num(s, "steps"),
            arrivals,
            local_speeds: pairs(s, "local_speeds"),
            snapshots,
            fit_window: fw.first().copied().unwrap_or((f64::NAN, f64::NAN)),
        })
    }
}

/// Can this build run chains at all? (`Err` carries the reason, for the report.)
pub fn available() -> Result<(), String> {
    let spec = ChainSpec::new(4, 1e-5, Config::Sonic, 1e-3);
    crate::run::engines::build(&spec.scene()?)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// Least-squares slope of grain index against arrival time over a set of grains.
pub fn speed_of(arrivals: &[(usize, f64)]) -> f64 {
    let p: Vec<(f64, f64)> = arrivals.iter().map(|(k, t)| (*t, *k as f64)).collect();
    super::common::linfit(&p).0
}
