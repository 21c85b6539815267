//! Flat keys → a typed, validated `Scene`: types, ranges, required keys, combinations.

use super::error::{Origin, SceneError};
use super::schema::{self, KeyDef, Scope, Ty};
use super::types::*;
use super::value::{Flat, Val};
mod chain;
mod gas;

use chain::build_chain;
use gas::build_gas;

/// The keyframe stride when the scene gives none. A keyframe holds the whole state, so it
/// costs about as much as ~2000 gas events of N = 1000 to write (and its size grows with N):
/// the gas takes one every 100·N events (≥ 10 000), which keeps keyframes near 2 % of a
/// recorded run's time and bytes, and a seek re-simulates at most 100 events per grain.
/// A chain step costs only its active grains (a few dozen behind a sonic-vacuum front,
/// however long the chain) while a keyframe holds all N: every 10·N steps (≥ 10 000), so a
/// 10^6-grain run writes a 48 MB state every 10^7 steps, not every 10^4 (which made its
/// recording 100x slower than the run), and a seek re-simulates at most 10 steps per grain.
pub fn default_keyframe_every(system: &System) -> u64 {
    match system {
        System::Chain(c) => (10 * c.chain.grains as u64).max(10_000),
        System::Gas(g) => (100 * g.gas.grains as u64).max(10_000),
    }
}

/// Things worth saying about a valid scene (physically dubious, not forbidden).
pub type Warnings = Vec<String>;

pub(super) struct Reader<'a> {
    flat: &'a Flat,
    scope: Scope,
}

impl Reader<'_> {
    fn def(&self, key: &str) -> &'static KeyDef {
        schema::find(key).unwrap_or_else(|| panic!("scene key {key} missing from the schema"))
    }

    fn bad(&self, key: &str, val: &Val, origin: &Origin) -> SceneError {
        let def = self.def(key);
        SceneError::new(
            origin.clone(),
            key,
            format!("`{key}` = {val}: expected {}", def.ty.accepted()),
        )
    }

    /// `key` is present and valid, but not for this system: `why` says what it accepts.
    fn refuse(&self, key: &str, why: String) -> SceneError {
        let e = self
            .flat
            .get(key)
            .expect("a key read from the scene is present");
        SceneError::new(e.origin.clone(), key, why)
    }

    fn missing(&self, key: &str, why: &str) -> SceneError {
        let def = self.def(key);
        SceneError::new(
            Origin::Scene(self.flat.source.clone()),
            key,
            format!(
                "missing key `{key}` ({}){why}: expected {}",
                def.help,
                def.ty.accepted()
            ),
        )
    }

    fn f64(&self, key: &str) -> Result<Option<f64>, SceneError> {
        let Some(e) = self.flat.get(key) else {
            return Ok(None);
        };
        let x = match e.val {
            Val::Float(x) => x,
            Val::Int(i) => i as f64,
            _ => return Err(self.bad(key, &e.val, &e.origin)),
        };
        let Ty::Float {
            min,
            min_open,
            max,
            max_open,
        } = self.def(key).ty
        else {
            unreachable!("{key} is not a float key")
        };
        let ok = x.is_finite()
            && (if min_open { x > min } else { x >= min })
            && (if max_open { x < max } else { x <= max });
        if ok {
            Ok(Some(x))
        } else {
            Err(self.bad(key, &e.val, &e.origin))
        }
    }

    fn int(&self, key: &str) -> Result<Option<i64>, SceneError> {
        let Some(e) = self.flat.get(key) else {
            return Ok(None);
        };
        let i = match e.val {
            Val::Int(i) => i,
            // 1e6 written as a float is still a whole number.
            Val::Float(x) if x.fract() == 0.0 && x.abs() < 9.0e15 => x as i64,
            _ => return Err(self.bad(key, &e.val, &e.origin)),
        };
        let Ty::Int { min, max } = self.def(key).ty else {
            unreachable!("{key} is not an integer key")
        };
        if (min..=max).contains(&i) {
            Ok(Some(i))
        } else {
            Err(self.bad(key, &e.val, &e.origin))
        }
    }

    fn choice(&self, key: &str) -> Result<Option<&'static str>, SceneError> {
        let Some(e) = self.flat.get(key) else {
            return Ok(None);
        };
        let Ty::Choice(choices) = self.def(key).ty else {
            unreachable!("{key} is not a choice key")
        };
        match &e.val {
            Val::Str(s) => match choices.iter().find(|c| **c == s.as_str()) {
                Some(c) => Ok(Some(*c)),
                None => Err(self.bad(key, &e.val, &e.origin)),
            },
            v => Err(self.bad(key, v, &e.origin)),
        }
    }

    fn text(&self, key: &str) -> Result<Option<String>, SceneError> {
        let Some(e) = self.flat.get(key) else {
            return Ok(None);
        };
        match &e.val {
            Val::Str(s) => Ok(Some(s.clone())),
            v => Err(self.bad(key, v, &e.origin)),
        }
    }

    fn bool(&self, key: &str) -> Result<Option<bool>, SceneError> {
        let Some(e) = self.flat.get(key) else {
            return Ok(None);
        };
        match &e.val {
            Val::Bool(b) => Ok(Some(*b)),
            Val::Str(s) if s == "on" => Ok(Some(true)),
            v => Err(self.bad(key, v, &e.origin)),
        }
    }

    fn list(&self, key: &str) -> Result<Option<Vec<f64>>, SceneError> {
        let Some(e) = self.flat.get(key) else {
            return Ok(None);
        };
        let Ty::FloatList { min, max_len } = self.def(key).ty else {
            unreachable!()
        };
        let Val::List(items) = &e.val else {
            return Err(self.bad(key, &e.val, &e.origin));
        };
        if items.len() > max_len {
            return Err(SceneError::new(
                e.origin.clone(),
                key,
                format!(
                    "`{key}` has {} entries: expected {}",
                    items.len(),
                    self.def(key).ty.accepted()
                ),
            ));
        }
        let mut out = Vec::with_capacity(items.len());
        for it in items {
            let x = match it {
                Val::Float(x) => *x,
                Val::Int(i) => *i as f64,
                _ => return Err(self.bad(key, &e.val, &e.origin)),
            };
            if !x.is_finite() || x < min {
                return Err(self.bad(key, &e.val, &e.origin));
            }
            out.push(x);
        }
        Ok(Some(out))
    }

    fn effect(&self, key: &str) -> bool {
        self.flat.has_table(key)
    }

    /// Every key present must be known for this kind of scene.
    fn check_known(&self) -> Result<(), SceneError> {
        for (k, e) in &self.flat.entries {
            if e.val == Val::Table && schema::GROUPS.contains(&k.as_str()) {
                continue;
            }
            match schema::find(k) {
                Some(def) if def.scope == Scope::Both || def.scope == self.scope => {
                    if def.ty == Ty::Effect && e.val != Val::Table {
                        return Err(self.bad(k, &e.val, &e.origin));
                    }
                    if def.ty != Ty::Effect && e.val == Val::Table {
                        return Err(SceneError::new(
                            e.origin.clone(),
                            k.clone(),
                            format!(
                                "`{k}` is a value, not a table: expected {}",
                                def.ty.accepted()
                            ),
                        ));
                    }
                }
                Some(_) => {
                    let kind = if self.scope == Scope::Chain {
                        "chain"
                    } else {
                        "gas"
                    };
                    return Err(SceneError::new(
                        e.origin.clone(),
                        k.clone(),
                        format!("`{k}` is not a key of a {kind} scene (kind = \"{kind}\")"),
                    ));
                }
                None => {
                    let hint = schema::suggest(k, self.scope)
                        .map(|s| format!("; did you mean `{s}`?"))
                        .unwrap_or_else(|| "; `grainline scenes --keys` lists every key".into());
                    return Err(SceneError::new(
                        e.origin.clone(),
                        k.clone(),
                        format!("unknown key `{k}`{hint}"),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// Build and validate a scene. `default_name` is used when the scene has no `name`.
pub fn build(flat: &Flat, default_name: &str) -> Result<(Scene, Warnings), SceneError> {
    let kind_entry = flat.get("kind").ok_or_else(|| {
        SceneError::new(
            Origin::Scene(flat.source.clone()),
            "kind",
            "missing key `kind`: expected one of: chain, gas",
        )
    })?;
    let scope = match &kind_entry.val {
        Val::Str(s) if s == "chain" => Scope::Chain,
        Val::Str(s) if s == "gas" => Scope::Gas,
        v => {
            return Err(SceneError::new(
                kind_entry.origin.clone(),
                "kind",
                format!("`kind` = {v}: expected one of: chain, gas"),
            ));
        }
    };
    let r = Reader { flat, scope };
    r.check_known()?;
    let mut warnings = Warnings::new();
    let name = r.text("name")?.unwrap_or_else(|| default_name.to_string());
    let description = r.text("description")?.unwrap_or_default();
    let run = RunSettings {
        t_end: r.f64("run.t_end")?,
        collisions: if scope == Scope::Gas {
            r.int("run.collisions")?.map(|c| c as u64)
        } else {
            None
        },
        seed: r.int("run.seed")?.unwrap_or(1) as u64,
        allow_long: r.bool("run.allow_long")?.unwrap_or(false),
    };
    let system = match scope {
        Scope::Chain => System::Chain(build_chain(&r, &run, &mut warnings)?),
        _ => System::Gas(build_gas(&r, &run, &mut warnings)?),
    };
    let record = RecordSettings {
        every: r.int("record.every")?.unwrap_or(1) as u64,
        keyframe_every: match r.int("record.keyframe_every")? {
            Some(k) => k as u64,
            None => default_keyframe_every(&system),
        },
    };
    let scene = Scene {
        name,
        description,
        system,
        run,
        record,
    };
    // Last, so the estimate sees every default: nothing sized by a count is allocated and
    // nothing endless starts unless this passes.
    super::budget::check(&scene, scene.run.allow_long).map_err(|(keys, msg)| {
        // Point at the key the user changed (a --set flag, the TUI form) when one did.
        let key = keys
            .iter()
            .find(|k| matches!(flat.get(k), Some(e) if matches!(e.origin, Origin::Flag(_))))
            .or_else(|| keys.iter().find(|k| flat.get(k).is_some()))
            .unwrap_or(&keys[0]);
        SceneError::new(flat.origin_of(key), *key, msg)
    })?;
    Ok((scene, warnings))
}

pub(super) fn required_f64(r: &Reader, key: &str, why: &str) -> Result<f64, SceneError> {
    r.f64(key)?.ok_or_else(|| r.missing(key, why))
}
