//! How fast a watched run goes: paced in simulated time (the default, so a preset lasts
//! about half a minute of wall time), capped in steps per second, or as fast as possible.
//! One control is in force at a time; `+`/`-` scale it, `m` toggles "max", and a restart
//! keeps it. Headless runs never see any of this.

use super::app::App;
use super::series::num;
use crate::run::Command;
use crate::scene::Scene;

/// Wall seconds a preset's run should take at the default pace.
pub const WATCH_S: f64 = 30.0;
/// `+`/`-` multiply or divide by this.
pub const STEP: f64 = 2.0;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Speed {
    /// The scene's default pace: t_end / WATCH_S (max when the run ends on a count instead).
    Auto,
    /// As fast as possible.
    Max,
    /// Simulated time per wall second.
    Pace(f64),
    /// Steps (gas: events) per wall second.
    Rate(f64),
}

/// `--pace` / `:pace=`: a positive number of simulated time units per wall second, `max`
/// (as fast as possible) or `auto` (the scene's default).
pub fn parse_pace(text: &str) -> Result<Speed, String> {
    match text.trim().to_ascii_lowercase().as_str() {
        "max" => Ok(Speed::Max),
        "auto" | "default" => Ok(Speed::Auto),
        t => match t.parse::<f64>() {
            Ok(p) if p.is_finite() && p > 0.0 => Ok(Speed::Pace(p)),
            _ => Err(format!(
                "`{text}`: expected simulated time per second (a number > 0), max or auto"
            )),
        },
    }
}

/// `:rate=`: steps per second > 0, or `max`.
pub fn parse_rate(text: &str) -> Result<Speed, String> {
    match text.trim().to_ascii_lowercase().as_str() {
        "max" => Ok(Speed::Max),
        t => match t.parse::<f64>() {
            Ok(r) if r.is_finite() && r > 0.0 => Ok(Speed::Rate(r)),
            _ => Err(format!(
                "`{text}`: expected a number of steps per second > 0, or max"
            )),
        },
    }
}

/// The default pace of a scene: its run lasts about WATCH_S wall seconds if the machine
/// keeps up (`None` for a run that ends on a collision count: nothing to divide).
pub fn default_pace(scene: &Scene) -> Option<f64> {
    scene
        .run
        .t_end
        .filter(|t| t.is_finite() && *t > 0.0)
        .map(|t| super::steer::tidy(t / WATCH_S))
}

impl Speed {
    /// What a run of this scene is actually given (never `Auto`).
    pub fn resolve(self, scene: &Scene) -> Speed {
        match self {
            Speed::Auto => default_pace(scene).map_or(Speed::Max, Speed::Pace),
            s => s,
        }
    }

    /// The controller commands that put this speed in force (one control at a time).
    pub fn commands(self) -> [Command; 2] {
        match self {
            Speed::Pace(p) => [Command::Rate(None), Command::Pace(Some(p))],
            Speed::Rate(r) => [Command::Pace(None), Command::Rate(Some(r))],
            Speed::Max | Speed::Auto => [Command::Rate(None), Command::Pace(None)],
        }
    }

    /// For a readout row: "7.333 t/s", "2000/s", "max".
    pub fn short(self) -> String {
        match self {
            Speed::Pace(p) => format!("{} t/s", num(p)),
            Speed::Rate(r) => format!("{}/s", num(r)),
            Speed::Max | Speed::Auto => "max".into(),
        }
    }

    /// "pace 7.333 t/s", "2000 steps/s", "max" (`unit` names the gas engine's events).
    pub fn label(self, unit: &str) -> String {
        match self {
            Speed::Pace(p) => format!("pace {} t/s", num(p)),
            Speed::Rate(r) => format!("{} {unit}/s", num(r)),
            Speed::Max => "max".into(),
            Speed::Auto => format!("the scene's pace (t_end / {WATCH_S})"),
        }
    }
}

impl App {
    /// Put a speed in force for the live run, and keep it for restarts.
    pub(super) fn set_speed(&mut self, speed: Speed) {
        let Some(run) = &mut self.live else {
            self.speed = speed;
            return;
        };
        let speed = speed.resolve(&run.state.loaded.scene);
        if speed != Speed::Max {
            self.before_max = speed;
        }
        self.speed = speed;
        run.state.speed = speed;
        for c in speed.commands() {
            run.send(c);
        }
    }

    /// `+` (faster) / `-` (slower): scale whatever is in force by STEP. From "max", slower
    /// starts at half the speed the run was going (in simulated time per second).
    pub(super) fn scale_speed(&mut self, faster: bool) {
        let Some(run) = &self.live else { return };
        let f = if faster { STEP } else { 1.0 / STEP };
        let next = match run.state.speed {
            Speed::Pace(p) => Speed::Pace(super::steer::tidy(p * f)),
            Speed::Rate(r) => Speed::Rate(super::steer::tidy(r * f)),
            Speed::Max | Speed::Auto if faster => {
                return self.say("already as fast as possible (m toggles max)", false);
            }
            Speed::Max | Speed::Auto => {
                let now = run.state.sim_per_s().filter(|v| *v > 0.0);
                let p = now
                    .map(|v| v / STEP)
                    .or_else(|| default_pace(&run.state.loaded.scene))
                    .unwrap_or(1.0);
                Speed::Pace(super::steer::tidy(p))
            }
        };
        self.set_speed(next);
    }

    /// `m`: as fast as possible, or back to the pace (or cap) before.
    pub(super) fn toggle_max(&mut self) {
        let Some(run) = &self.live else { return };
        let next = if run.state.speed == Speed::Max {
            self.before_max
        } else {
            Speed::Max
        };
        self.set_speed(next);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pace_and_rate_parse() {
        assert_eq!(parse_pace("4"), Ok(Speed::Pace(4.0)));
        assert_eq!(parse_pace("MAX"), Ok(Speed::Max));
        assert_eq!(parse_pace("auto"), Ok(Speed::Auto));
        assert!(parse_pace("0").unwrap_err().contains("`0`"));
        assert_eq!(parse_rate("2000"), Ok(Speed::Rate(2000.0)));
        assert!(parse_rate("-1").is_err());
    }

    #[test]
    fn the_default_pace_comes_from_t_end() {
        let l = crate::scene::load("chain-gravity-b4", &[]).unwrap();
        let t_end = l.scene.run.t_end.unwrap();
        assert_eq!(
            Speed::Auto.resolve(&l.scene),
            Speed::Pace(super::super::steer::tidy(t_end / WATCH_S))
        );
    }
}
