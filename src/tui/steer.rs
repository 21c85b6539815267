//! Steering a live run from keys and the `:` prompt: speed caps, wall temperatures and γ.
//! A change is checked the way `--set` would check it (the scene rebuilt with it, so the
//! messages are the CLI's) before a Command is sent; the run's scene then carries it, so a
//! restart or the form starts from the parameters as they are now.

use super::app::App;
use crate::run::{Command, Steer};
use crate::scene;

/// Three scalings by 1.1 should read 3.993, not 3.9930000000000003: keep 6 significant digits.
pub fn tidy(x: f64) -> f64 {
    format!("{x:.5e}").parse().unwrap_or(x)
}

/// The scene keys a change sets, as `--set` assignments.
fn assignments(s: &Steer) -> Vec<String> {
    match s {
        Steer::WallTemperatures { t_left, t_right } => vec![
            format!("effects.walls.t_left={t_left}"),
            format!("effects.walls.t_right={t_right}"),
        ],
        Steer::Gamma(g) => vec![format!("effects.dissipation.gamma={g}")],
    }
}

impl App {
    /// `None` while a run can be steered; otherwise why not.
    pub(super) fn not_steerable(&self) -> Option<&'static str> {
        match &self.live {
            None => Some("no run to change"),
            Some(r) if r.state.status.end.is_some() || r.crashed.is_some() => {
                Some("the run has ended: r restarts it, e edits its parameters")
            }
            Some(_) => None,
        }
    }

    pub(super) fn steer(&mut self, change: Result<Steer, String>) {
        if let Some(why) = self.not_steerable() {
            return self.say(why, true);
        }
        let (change, run) = match (change, &mut self.live) {
            (Ok(s), Some(run)) => (s, run),
            (Err(e), _) => return self.say(e, true),
            _ => return,
        };
        let name = run.state.loaded.scene.name.clone();
        match scene::rebuild(&run.state.loaded.flat, &name, &assignments(&change)) {
            Ok(l) => {
                run.state.loaded = l;
                let msg = format!("changed: {}", change.describe());
                run.send(Command::Steer(change));
                self.say(msg, false);
            }
            // Quote what was typed, not the `--set` assignment it became.
            Err(e) => match &self.typed {
                Some(typed) => self.say(format!("`{typed}`: {}", e.message), true),
                None => self.say(e.to_string(), true),
            },
        }
    }

    pub(super) fn walls_now(&self) -> Result<(f64, f64), String> {
        self.live
            .as_ref()
            .and_then(|r| r.state.walls)
            .ok_or_else(|| "this scene has no thermal walls to change".to_string())
    }

    fn gamma_now(&self) -> Result<f64, String> {
        self.live
            .as_ref()
            .and_then(|r| r.state.gamma)
            .ok_or_else(|| "this scene has no dissipation (γ) to change".to_string())
    }

    pub(super) fn scale_wall(&mut self, which: usize, f: f64) {
        let change = self.walls_now().map(|(l, r)| {
            let (t_left, t_right) = if which == 0 {
                (tidy(l * f), r)
            } else {
                (l, tidy(r * f))
            };
            Steer::WallTemperatures { t_left, t_right }
        });
        self.steer(change);
    }

    pub(super) fn scale_gamma(&mut self, f: f64) {
        let change = self.gamma_now().map(|g| Steer::Gamma(tidy(g * f)));
        self.steer(change);
    }

    pub(super) fn toggle_recording(&mut self) {
        if let Some(why) = self.not_steerable() {
            return self.say(why, true);
        }
        let Some(run) = &mut self.live else { return };
        let on = !run.state.status.recording;
        run.send(Command::Record(on));
        self.say(if on { "recording on" } else { "recording off" }, false);
    }

    /// `t_left=4`, `t_right=6`, `gamma=1e-3`, `pace=4`, `rate=1000` (or `=max`). Keys are
    /// read case-insensitively (`T_left`, as the gas view spells it), and errors quote what
    /// was typed.
    pub(super) fn steer_text(&mut self, text: &str) {
        let chain = self.live.as_ref().is_none_or(|r| r.state.is_chain());
        let accepted = steer_keys(chain);
        let Some((k, v)) = text.split_once(['=', ' ']) else {
            return self.say(format!("`{text}`: expected key=value ({accepted})"), true);
        };
        let (k, v) = (k.trim(), v.trim());
        let key = k.to_lowercase();
        let speed = match key.as_str() {
            "pace" => Some(super::speed::parse_pace(v)),
            "rate" => Some(super::speed::parse_rate(v)),
            _ => None,
        };
        if let Some(s) = speed {
            return match s {
                Ok(s) => {
                    self.set_speed(s);
                    let label = self.live.as_ref().map(|r| r.state.speed);
                    let unit = if chain { "steps" } else { "events" };
                    self.say(format!("speed: {}", label.unwrap_or(s).label(unit)), false)
                }
                Err(e) => self.say(
                    format!("`{text}`: {}", e.trim_start_matches(&format!("`{v}`: "))),
                    true,
                ),
            };
        }
        let target = match key.as_str() {
            "t_left" | "tleft" | "effects.walls.t_left" => Some(0),
            "t_right" | "tright" | "effects.walls.t_right" => Some(1),
            "gamma" | "γ" | "effects.dissipation.gamma" => Some(2),
            _ => None,
        };
        let Some(target) = target else {
            let known = crate::scene::schema::KEYS.iter().any(|d| d.key == key);
            return self.say(
                if known {
                    format!("`{k}` cannot change mid-run ({accepted} can); e edits and restarts")
                } else {
                    format!("`{k}`: unknown key; accepted here: {accepted}")
                },
                true,
            );
        };
        let Ok(x) = v.parse::<f64>() else {
            return self.say(format!("`{text}`: expected a number"), true);
        };
        let change = match target {
            0 => self.walls_now().map(|(_, r)| Steer::WallTemperatures {
                t_left: x,
                t_right: r,
            }),
            1 => self.walls_now().map(|(l, _)| Steer::WallTemperatures {
                t_left: l,
                t_right: x,
            }),
            _ => self.gamma_now().map(|_| Steer::Gamma(x)),
        };
        self.typed = Some(text.to_string());
        self.steer(change);
        self.typed = None;
    }
}

/// The keys the `:` prompt takes mid-run.
pub fn steer_keys(chain: bool) -> &'static str {
    if chain {
        "pace, rate"
    } else {
        "t_left, t_right, gamma, pace, rate"
    }
}

#[cfg(test)]
mod tests {
    use super::tidy;

    #[test]
    fn scaled_values_stay_readable() {
        assert_eq!(tidy(3.0 * 1.1), 3.3);
        assert_eq!(tidy(tidy(tidy(3.0 * 1.1) * 1.1) * 1.1), 3.993);
        assert_eq!(tidy(1e-4 / 2.0), 5e-5);
    }
}
