//! A sweep plan: parameter axes (`--vary key=a,b,c | key=a:b:n`, keys joined by `+` move
//! together) crossed into points, each run for a number of seeds.

use serde::{Deserialize, Serialize};

/// One axis: the keys it sets (all to the same value) and the values it takes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    pub keys: Vec<String>,
    pub values: Vec<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    pub scene: String,
    /// Overrides applied to every point (`--set`).
    pub sets: Vec<String>,
    pub axes: Vec<Axis>,
    pub seeds: u64,
    /// Seeds are base_seed, base_seed + 1, …
    pub base_seed: u64,
}

#[derive(Debug, thiserror::Error, PartialEq)]
#[error("--vary {spec}: {why}")]
pub struct AxisError {
    pub spec: String,
    pub why: String,
}

/// Parse `key=v1,v2,…` or `key=a:b:n` (n values from a to b inclusive; `a:b:n:log` spaces
/// them geometrically). Several keys may share one axis: `gas.grains+gas.length=100,200`.
pub fn parse_axis(spec: &str) -> Result<Axis, AxisError> {
    let err = |why: &str| AxisError {
        spec: spec.to_string(),
        why: why.to_string(),
    };
    let (keys, vals) = spec
        .split_once('=')
        .ok_or_else(|| err("expected key=v1,v2,… or key=a:b:n"))?;
    let keys: Vec<String> = keys.split('+').map(|k| k.trim().to_string()).collect();
    if keys.iter().any(|k| k.is_empty()) {
        return Err(err("empty key"));
    }
    let parts: Vec<&str> = vals.split(':').collect();
    let values = if parts.len() == 3 || (parts.len() == 4 && parts[3] == "log") {
        let num = |s: &str| {
            s.trim()
                .parse::<f64>()
                .map_err(|_| err(&format!("`{s}` is not a number")))
        };
        let (a, b) = (num(parts[0])?, num(parts[1])?);
        let n: usize = parts[2]
            .trim()
            .parse()
            .map_err(|_| err("the third field of a:b:n must be a whole number ≥ 2"))?;
        // The values are listed at once, and each point's scene is checked before a run.
        if !(2..=MAX_AXIS_VALUES).contains(&n) {
            return Err(err("a:b:n needs n in [2, 1e6]"));
        }
        let log = parts.len() == 4;
        if log && (a <= 0.0 || b <= 0.0) {
            return Err(err("a log range needs a > 0 and b > 0"));
        }
        let integral =
            !parts[0].contains(['.', 'e', 'E']) && !parts[1].contains(['.', 'e', 'E']) && !log;
        (0..n)
            .map(|i| {
                let f = i as f64 / (n - 1) as f64;
                let x = if log {
                    a * (b / a).powf(f)
                } else {
                    a + (b - a) * f
                };
                if integral && (b - a) as i64 % (n as i64 - 1) == 0 {
                    format!("{}", x.round() as i64)
                } else {
                    format!("{x}")
                }
            })
            .collect()
    } else if parts.len() == 1 {
        vals.split(',')
            .map(|v| v.trim().to_string())
            .filter(|v| !v.is_empty())
            .collect::<Vec<_>>()
    } else {
        return Err(err("expected key=v1,v2,… or key=a:b:n or key=a:b:n:log"));
    };
    if values.is_empty() {
        return Err(err("no values"));
    }
    Ok(Axis { keys, values })
}

/// Most values of one `a:b:n` axis.
pub const MAX_AXIS_VALUES: usize = 1_000_000;

/// Most tasks (points × seeds) a sweep plans: each is a queue entry (~32 bytes while
/// planning, checked against memory too) and a result file.
pub const MAX_TASKS: usize = 1_000_000_000;

impl Plan {
    /// Points × seeds, or None beyond [`MAX_TASKS`] (checked before anything is listed).
    pub fn task_count(&self) -> Option<usize> {
        let mut n = usize::try_from(self.seeds).ok()?;
        for a in &self.axes {
            n = n.checked_mul(a.values.len())?;
        }
        (n <= MAX_TASKS).then_some(n)
    }

    /// Every point as its list of `key=value` overrides (axes crossed, first axis slowest).
    pub fn points(&self) -> Vec<Vec<String>> {
        let mut points = vec![Vec::new()];
        for axis in &self.axes {
            let mut next = Vec::with_capacity(points.len() * axis.values.len());
            for p in &points {
                for v in &axis.values {
                    let mut q = p.clone();
                    q.extend(axis.keys.iter().map(|k| format!("{k}={v}")));
                    next.push(q);
                }
            }
            points = next;
        }
        points
    }

    pub fn seed(&self, s: u64) -> u64 {
        self.base_seed + s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_and_lists() {
        assert_eq!(parse_axis("a=1,2,3").unwrap().values, ["1", "2", "3"]);
        assert_eq!(
            parse_axis("a=6:21:6").unwrap().values,
            ["6", "9", "12", "15", "18", "21"]
        );
        assert_eq!(parse_axis("a=0.0:1.0:3").unwrap().values, ["0", "0.5", "1"]);
        assert_eq!(
            parse_axis("a=1:100:3:log").unwrap().values,
            ["1", "10", "100"]
        );
        let linked = parse_axis("gas.grains+gas.length=100,200").unwrap();
        assert_eq!(linked.keys, ["gas.grains", "gas.length"]);
        assert!(parse_axis("a=1:2").is_err());
        assert!(parse_axis("a").is_err());
        assert!(parse_axis("a=1:2:1").is_err());
    }

    #[test]
    fn points_cross_axes() {
        let plan = Plan {
            scene: "s".into(),
            sets: vec![],
            axes: vec![
                parse_axis("a=1,2").unwrap(),
                parse_axis("b+c=x,y,z").unwrap(),
            ],
            seeds: 1,
            base_seed: 1,
        };
        let p = plan.points();
        assert_eq!(p.len(), 6);
        assert_eq!(p[0], ["a=1", "b=x", "c=x"]);
        assert_eq!(p[5], ["a=2", "b=z", "c=z"]);
    }
}
