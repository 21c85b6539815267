//! Flat keys → a typed, validated `Scene`: types, ranges, required keys, combinations.

use super::error::{Origin, SceneError};
use super::schema::{self, KeyDef, Scope, Ty};
use super::types::*;
use super::value::{Flat, Val};
use crate::physics::chain::params::*;
use crate::physics::gas::params::*;

/// Things worth saying about a valid scene (physically dubious, not forbidden).
pub type Warnings = Vec<String>;

struct Reader<'a> {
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
        let Ty::FloatList { min } = self.def(key).ty else {
            unreachable!()
        };
        let Val::List(items) = &e.val else {
            return Err(self.bad(key, &e.val, &e.origin));
        };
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
    };
    let record = RecordSettings {
        every: r.int("record.every")?.unwrap_or(1) as u64,
        keyframe_every: r.int("record.keyframe_every")?.unwrap_or(10_000) as u64,
    };
    let system = match scope {
        Scope::Chain => System::Chain(build_chain(&r, &run, &mut warnings)?),
        _ => System::Gas(build_gas(&r, &run, &mut warnings)?),
    };
    Ok((
        Scene {
            name,
            description,
            system,
            run,
            record,
        },
        warnings,
    ))
}

fn required_f64(r: &Reader, key: &str, why: &str) -> Result<f64, SceneError> {
    r.f64(key)?.ok_or_else(|| r.missing(key, why))
}

fn build_chain(
    r: &Reader,
    run: &RunSettings,
    warnings: &mut Warnings,
) -> Result<ChainSetup, SceneError> {
    let grains = r
        .int("chain.grains")?
        .ok_or_else(|| r.missing("chain.grains", ""))? as usize;
    let b = r.f64("chain.b")?.unwrap_or(0.0);
    let precompression = if r.effect("effects.precompression") {
        Some(required_f64(
            r,
            "effects.precompression.delta",
            " because [effects.precompression] is on",
        )?)
    } else {
        None
    };
    let gravity = if r.effect("effects.gravity") {
        Some(required_f64(
            r,
            "effects.gravity.g",
            " because [effects.gravity] is on",
        )?)
    } else {
        None
    };
    if precompression.is_some() && gravity.is_some() {
        return Err(SceneError::new(
            r.flat.origin_of("effects.gravity"),
            "effects.gravity",
            "effects.precompression and effects.gravity cannot be combined: choose one (set the other off)",
        ));
    }
    let bottom_wall = gravity.is_some() || r.effect("effects.wall");
    if run.t_end.is_none() {
        return Err(r.missing("run.t_end", " for a chain scene"));
    }
    let method = match r.choice("integrator.method")?.unwrap_or("gear6") {
        "gear6" => Method::Gear6,
        "verlet" => Method::Verlet,
        "rk4" => Method::Rk4,
        "dop853" => Method::Dop853,
        other => {
            let e = r.flat.get("integrator.method").expect("present");
            return Err(SceneError::new(
                e.origin.clone(),
                "integrator.method",
                format!(
                    "`integrator.method` = \"{other}\" is a gas method: a chain accepts one of: gear6, verlet, rk4, dop853"
                ),
            ));
        }
    };
    let dt = r.f64("integrator.dt")?.unwrap_or(1e-3);
    let alpha0 = match r.choice("integrator.alpha0")?.unwrap_or("3/20") {
        "3/16" => Alpha0::ThreeSixteenths,
        _ => Alpha0::ThreeTwentieths,
    };
    let impact = if r.effect("integrator.impact") {
        let until = required_f64(
            r,
            "integrator.impact.until",
            " because [integrator.impact] is on",
        )?;
        let idt = required_f64(
            r,
            "integrator.impact.dt",
            " because [integrator.impact] is on",
        )?;
        if idt > dt {
            return Err(SceneError::new(
                r.flat.origin_of("integrator.impact.dt"),
                "integrator.impact.dt",
                format!(
                    "`integrator.impact.dt` = {idt}: expected a number ≤ integrator.dt = {dt} (it is the small step)"
                ),
            ));
        }
        Some(ImpactSteps { until, dt: idt })
    } else {
        None
    };
    let integrator = IntegratorParams {
        method,
        dt,
        alpha0,
        tolerance: r.f64("integrator.tolerance")?.unwrap_or(1e-9),
        impact,
        active_region: r.bool("integrator.active_region")?.unwrap_or(true),
    };
    if let Some(delta) = precompression {
        // The linearised sound speed sets the stiffest time scale: warn when dt resolves it badly.
        let k = 1.5 * delta.sqrt() + 6.0 * b * delta.powi(5);
        let period = std::f64::consts::PI / k.sqrt();
        if dt > period / 20.0 {
            warnings.push(format!(
                "integrator.dt = {dt} resolves the fastest contact oscillation (period {period:.3e}) with fewer than 20 steps; expect drift"
            ));
        }
    }
    let observe = ChainObserve {
        fit_skip: r
            .int("observe.fit_skip")?
            .map_or((grains / 5).min(20), |v| v as usize),
        fit_tail: r
            .int("observe.fit_tail")?
            .map_or((grains / 10).min(10), |v| v as usize),
        local_window: r.int("observe.local_window")?.unwrap_or(10) as usize,
        snapshots: r.list("observe.snapshots")?.unwrap_or_default(),
    };
    if observe.fit_skip + observe.fit_tail + 2 > grains {
        return Err(SceneError::new(
            r.flat.origin_of("observe.fit_skip"),
            "observe.fit_skip",
            format!(
                "observe.fit_skip + observe.fit_tail = {} leaves fewer than 2 of {grains} grains for the speed fit: expected fit_skip + fit_tail ≤ {}",
                observe.fit_skip + observe.fit_tail,
                grains - 2
            ),
        ));
    }
    Ok(ChainSetup {
        chain: ChainParams {
            grains,
            b,
            precompression,
            gravity,
            bottom_wall,
        },
        integrator,
        observe,
    })
}

fn build_gas(
    r: &Reader,
    run: &RunSettings,
    warnings: &mut Warnings,
) -> Result<GasSetup, SceneError> {
    let grains = r
        .int("gas.grains")?
        .ok_or_else(|| r.missing("gas.grains", ""))? as usize;
    let length = r.f64("gas.length")?.unwrap_or(grains as f64);
    let dissipation = if r.effect("effects.dissipation") {
        let model = match r.choice("effects.dissipation.model")? {
            Some("momentum-conserving") => DissipationModel::MomentumConserving,
            Some(_) => DissipationModel::MomentumDissipating,
            None => {
                return Err(r.missing(
                    "effects.dissipation.model",
                    " because [effects.dissipation] is on",
                ));
            }
        };
        let gamma = required_f64(
            r,
            "effects.dissipation.gamma",
            " because [effects.dissipation] is on",
        )?;
        let limit = model.gamma_limit();
        if gamma >= limit {
            let (name, bound) = match model {
                DissipationModel::MomentumConserving => {
                    ("model M (momentum-conserving)", "√2 ≈ 1.41421")
                }
                DissipationModel::MomentumDissipating => {
                    ("model D (momentum-dissipating)", "2√2 ≈ 2.82843")
                }
            };
            return Err(SceneError::new(
                r.flat.origin_of("effects.dissipation.gamma"),
                "effects.dissipation.gamma",
                format!(
                    "`effects.dissipation.gamma` = {gamma}: {name} needs 0 < γ < {bound} (otherwise the grains never separate)"
                ),
            ));
        }
        Some(Dissipation { model, gamma })
    } else {
        None
    };
    let walls = if r.effect("effects.walls") {
        let kind = match r.choice("effects.walls.kind")?.unwrap_or("flux-weighted") {
            "gaussian" => WallKind::Gaussian,
            _ => WallKind::FluxWeighted,
        };
        let t_left = required_f64(r, "effects.walls.t_left", " because [effects.walls] is on")?;
        let t_right = required_f64(r, "effects.walls.t_right", " because [effects.walls] is on")?;
        Some(Walls {
            kind,
            t_left,
            t_right,
        })
    } else {
        None
    };
    if let (Some(d), Some(w)) = (dissipation, walls) {
        // Eq 2.15 with t0 restored: heat crosses N grains only if γ t0 ≲ 1 - (T_cold/T_hot)^{1/N}.
        let (hot, cold) = (w.t_left.max(w.t_right), w.t_left.min(w.t_right));
        let bound = 1.0 - (cold / hot).powf(1.0 / grains as f64);
        let gt0 = d.gamma * d.model.contact_time(d.gamma);
        if hot > cold && gt0 > bound {
            warnings.push(format!(
                "γ t0 = {gt0:.3e} exceeds the transport bound 1 - (T_cold/T_hot)^(1/N) = {bound:.3e} (thesis eq 2.15): little heat will cross the gas"
            ));
        }
    }
    let engine = match r.choice("integrator.method")?.unwrap_or("event") {
        "event" => GasEngine::Event,
        "soft" => GasEngine::Soft,
        other => {
            let e = r.flat.get("integrator.method").expect("present");
            return Err(SceneError::new(
                e.origin.clone(),
                "integrator.method",
                format!(
                    "`integrator.method` = \"{other}\" is a chain method: a gas accepts one of: event, soft"
                ),
            ));
        }
    };
    let dt = r.f64("integrator.dt")?.unwrap_or(1e-2);
    if engine == GasEngine::Soft {
        let t0 = dissipation.map_or(std::f64::consts::PI / std::f64::consts::SQRT_2, |d| {
            d.model.contact_time(d.gamma)
        });
        if dt > t0 / 10.0 {
            warnings.push(format!(
                "integrator.dt = {dt} resolves the contact duration t0 = {t0:.3} with fewer than 10 steps"
            ));
        }
    }
    if run.t_end.is_none() && run.collisions.is_none() {
        return Err(r.missing("run.t_end", " (or run.collisions) for a gas scene"));
    }
    let gas = GasParams {
        grains,
        length,
        dissipation,
        walls,
        initial_temperature: r.f64("initial.temperature")?.unwrap_or(1.0),
        placement: match r.choice("initial.placement")?.unwrap_or("random") {
            "lattice" => Placement::Lattice,
            _ => Placement::Random,
        },
        engine,
        dt,
    };
    let observe = GasObserve {
        bins: r.int("observe.bins")?.unwrap_or(20) as usize,
        warmup_fraction: r.f64("observe.warmup_fraction")?.unwrap_or(0.25),
        sample_dt: r.f64("observe.sample_dt")?,
    };
    Ok(GasSetup { gas, observe })
}
