//! The tidy result table of a sweep: one row per (point, field) with the mean over seeds and
//! its standard error. Wall-clock quantities are left out (they go to timings.csv), so the
//! table depends only on the scene, the sweep and the seeds.

use super::plan::Plan;
use super::sweep::TaskResult;
use serde::Serialize;

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    pub point: usize,
    /// The point's `key=value` overrides.
    pub sets: Vec<String>,
    pub field: String,
    pub n: usize,
    pub mean: f64,
    /// Standard error of the mean (0 with one seed).
    pub stderr: f64,
    /// Largest |value| of any seed (printed for checks such as the balance error; not in
    /// the CSV or JSON).
    #[serde(skip)]
    pub max_abs: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table {
    pub rows: Vec<Row>,
    pub missing_tasks: usize,
}

/// Fields that measure the machine, not the physics.
pub fn is_timing(field: &str) -> bool {
    field.contains("per_s") || field.contains("wall")
}

fn numeric_fields(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, f64)>) {
    match v {
        serde_json::Value::Number(n) => {
            if let Some(x) = n.as_f64() {
                out.push((prefix.to_string(), x));
            }
        }
        serde_json::Value::Bool(b) => out.push((prefix.to_string(), f64::from(u8::from(*b)))),
        serde_json::Value::Array(a) if a.len() <= 256 && a.iter().all(|x| x.is_number()) => {
            for (i, x) in a.iter().enumerate() {
                numeric_fields(&format!("{prefix}[{i}]"), x, out);
            }
        }
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                numeric_fields(&key, x, out);
            }
        }
        _ => {}
    }
}

pub fn aggregate(plan: &Plan, results: &[TaskResult], missing: usize) -> Table {
    let mut rows = Vec::new();
    for (p, sets) in plan.points().iter().enumerate() {
        let mut per_field: Vec<(String, Vec<f64>)> = Vec::new();
        let mut mine: Vec<&TaskResult> = results.iter().filter(|r| r.point == p).collect();
        mine.sort_by_key(|r| r.seed);
        for r in mine {
            let mut f = Vec::new();
            numeric_fields("", &r.summary, &mut f);
            for (k, x) in f {
                if is_timing(&k) {
                    continue;
                }
                match per_field.iter_mut().find(|(pk, _)| *pk == k) {
                    Some((_, v)) => v.push(x),
                    None => per_field.push((k, vec![x])),
                }
            }
        }
        for (field, xs) in per_field {
            let n = xs.len();
            let mean = xs.iter().sum::<f64>() / n as f64;
            let var = if n > 1 {
                xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64
            } else {
                0.0
            };
            rows.push(Row {
                point: p,
                sets: sets.clone(),
                field,
                n,
                mean,
                stderr: (var / n as f64).sqrt(),
                max_abs: xs.iter().fold(0.0, |m: f64, x| m.max(x.abs())),
            });
        }
    }
    Table {
        rows,
        missing_tasks: missing,
    }
}

impl Table {
    pub fn to_csv(&self) -> String {
        let mut s = String::from("point,sets,field,n,mean,stderr\n");
        for r in &self.rows {
            s.push_str(&format!(
                "{},\"{}\",{},{},{:e},{:e}\n",
                r.point,
                r.sets.join(" "),
                r.field,
                r.n,
                r.mean,
                r.stderr
            ));
        }
        s
    }
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(self).expect("table serialises")
    }
    /// The mean of `field` at `point`, if present.
    pub fn get(&self, point: usize, field: &str) -> Option<&Row> {
        self.rows
            .iter()
            .find(|r| r.point == point && r.field == field)
    }
}
