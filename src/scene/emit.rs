//! A typed scene written back as a canonical scene file (every default spelled out).
//! `parse(emit(scene)) == scene` is the round-trip property the tests hold it to.

use super::types::*;
use crate::physics::gas::params::Placement;
use toml_edit::{DocumentMut, Item, Table, value};

fn table() -> Item {
    Item::Table(Table::new())
}

/// The resolved scene as TOML text.
pub fn to_toml(scene: &Scene) -> String {
    let mut doc = DocumentMut::new();
    doc["kind"] = value(scene.kind());
    doc["name"] = value(scene.name.as_str());
    doc["description"] = value(scene.description.as_str());
    match &scene.system {
        System::Chain(c) => {
            doc["chain"] = table();
            doc["chain"]["grains"] = value(c.chain.grains as i64);
            doc["chain"]["b"] = value(c.chain.b);
            let mut fx = Table::new();
            fx.set_implicit(true);
            if let Some(delta) = c.chain.precompression {
                let mut t = Table::new();
                t["delta"] = value(delta);
                fx["precompression"] = Item::Table(t);
            }
            if let Some(g) = c.chain.gravity {
                let mut t = Table::new();
                t["g"] = value(g);
                fx["gravity"] = Item::Table(t);
            } else if c.chain.bottom_wall {
                fx["wall"] = table();
            }
            if let Some(d) = c.chain.dissipation {
                let mut t = Table::new();
                t["model"] = value(d.model.name());
                t["gamma"] = value(d.gamma);
                fx["dissipation"] = Item::Table(t);
            }
            doc["effects"] = Item::Table(fx);
            let i = &c.integrator;
            doc["integrator"] = table();
            doc["integrator"]["method"] = value(i.method.name());
            doc["integrator"]["dt"] = value(i.dt);
            doc["integrator"]["alpha0"] = value(i.alpha0.name());
            doc["integrator"]["tolerance"] = value(i.tolerance);
            doc["integrator"]["active_region"] = value(i.active_region);
            if let Some(imp) = i.impact {
                let mut t = Table::new();
                t["until"] = value(imp.until);
                t["dt"] = value(imp.dt);
                doc["integrator"]["impact"] = Item::Table(t);
            }
            doc["observe"] = table();
            doc["observe"]["fit_skip"] = value(c.observe.fit_skip as i64);
            doc["observe"]["fit_tail"] = value(c.observe.fit_tail as i64);
            doc["observe"]["local_window"] = value(c.observe.local_window as i64);
            let mut arr = toml_edit::Array::new();
            for s in &c.observe.snapshots {
                arr.push(*s);
            }
            doc["observe"]["snapshots"] = value(arr);
        }
        System::Gas(g) => {
            let p = &g.gas;
            doc["gas"] = table();
            doc["gas"]["grains"] = value(p.grains as i64);
            doc["gas"]["length"] = value(p.length);
            if let Some(t0) = p.t0 {
                doc["gas"]["t0"] = value(t0);
            }
            let mut fx = Table::new();
            fx.set_implicit(true);
            if let Some(d) = p.dissipation {
                let mut t = Table::new();
                t["model"] = value(d.model.name());
                t["gamma"] = value(d.gamma);
                fx["dissipation"] = Item::Table(t);
            }
            if let Some(w) = p.walls {
                let mut t = Table::new();
                t["kind"] = value(w.kind.name());
                t["t_left"] = value(w.t_left);
                t["t_right"] = value(w.t_right);
                fx["walls"] = Item::Table(t);
            }
            doc["effects"] = Item::Table(fx);
            doc["initial"] = table();
            doc["initial"]["temperature"] = value(p.initial_temperature);
            doc["initial"]["placement"] = value(match p.placement {
                Placement::Random => "random",
                Placement::Lattice => "lattice",
            });
            doc["integrator"] = table();
            doc["integrator"]["method"] = value(p.engine.name());
            doc["integrator"]["dt"] = value(p.dt);
            doc["observe"] = table();
            doc["observe"]["bins"] = value(g.observe.bins as i64);
            doc["observe"]["warmup_fraction"] = value(g.observe.warmup_fraction);
            if let Some(s) = g.observe.sample_dt {
                doc["observe"]["sample_dt"] = value(s);
            }
        }
    }
    doc["run"] = table();
    if let Some(t) = scene.run.t_end {
        doc["run"]["t_end"] = value(t);
    }
    if let Some(c) = scene.run.collisions {
        doc["run"]["collisions"] = value(c as i64);
    }
    doc["run"]["seed"] = value(scene.run.seed as i64);
    // Only when set, so scenes (and recordings) that do not ask for it read as before.
    if scene.run.allow_long {
        doc["run"]["allow_long"] = value(true);
    }
    doc["record"] = table();
    doc["record"]["every"] = value(scene.record.every as i64);
    doc["record"]["keyframe_every"] = value(scene.record.keyframe_every as i64);
    doc.to_string()
}
