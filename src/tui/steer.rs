//! Steering a live run from keys and the `:` prompt: speed caps, wall temperatures and γ,
//! checked against what the scene has before a Command is sent.

use super::app::App;
use super::live::RATES;
use crate::run::{Command, Steer};

impl App {
    pub(super) fn set_rate(&mut self, dir: isize) {
        let Some(run) = &mut self.live else { return };
        let i = (run.state.rate as isize + dir).clamp(0, RATES.len() as isize - 1) as usize;
        run.state.rate = i;
        run.send(Command::Rate(RATES[i]));
    }

    pub(super) fn steer(&mut self, change: Result<Steer, String>) {
        match (change, &mut self.live) {
            (Ok(s), Some(run)) => {
                self.message = Some((format!("sent: {}", s.describe()), false));
                run.send(Command::Steer(s));
            }
            (Err(e), _) => self.say(e, true),
            _ => {}
        }
    }

    pub(super) fn walls_now(&self) -> Result<(f64, f64), String> {
        self.live
            .as_ref()
            .and_then(|r| r.state.walls)
            .ok_or_else(|| "this scene has no thermal walls to change".to_string())
    }

    pub(super) fn scale_wall(&mut self, which: usize, f: f64) {
        let change = self.walls_now().map(|(l, r)| {
            let (t_left, t_right) = if which == 0 { (l * f, r) } else { (l, r * f) };
            Steer::WallTemperatures { t_left, t_right }
        });
        self.steer(change);
    }

    pub(super) fn scale_gamma(&mut self, f: f64) {
        let g = self.live.as_ref().and_then(|r| r.state.gamma);
        self.steer(
            g.map(|g| Steer::Gamma(g * f))
                .ok_or_else(|| "this scene has no dissipation (γ) to change".into()),
        );
    }

    /// `t_left=4`, `t_right=6`, `gamma=1e-3`, `rate=1000` (or `rate=max`).
    pub(super) fn steer_text(&mut self, text: &str) {
        let Some((k, v)) = text.split_once(['=', ' ']) else {
            return self.say(
                format!("`{text}`: expected key=value (t_left, t_right, gamma, rate)"),
                true,
            );
        };
        let (k, v) = (k.trim(), v.trim());
        if k == "rate" {
            let r = if v == "max" {
                Ok(None)
            } else {
                v.parse::<f64>().map(Some).map_err(|_| ())
            };
            return match (r, &mut self.live) {
                (Ok(r), Some(run)) => run.send(Command::Rate(r)),
                _ => self.say(
                    format!("`{v}`: expected a number of steps per second, or max"),
                    true,
                ),
            };
        }
        let Ok(x) = v.parse::<f64>() else {
            return self.say(format!("`{v}`: expected a number"), true);
        };
        let change = match k {
            "t_left" => self.walls_now().map(|(_, r)| Steer::WallTemperatures {
                t_left: x,
                t_right: r,
            }),
            "t_right" => self.walls_now().map(|(l, _)| Steer::WallTemperatures {
                t_left: l,
                t_right: x,
            }),
            "gamma" | "γ" => Ok(Steer::Gamma(x)),
            _ => Err(format!(
                "`{k}` cannot change mid-run (t_left, t_right, gamma, rate can); e edits and restarts"
            )),
        };
        self.steer(change);
    }
}
