//! The small messages of a recording decoded: the scene, the end, and the scene facts
//! from the `grainline` metadata record (files whose `/run/scene` message is lost).

use super::RecordedEnd;
use crate::record::RecordError;
use crate::record::proto::Dec;
use crate::run::RunMeta;

pub(super) fn decode_scene(b: &[u8]) -> Result<(RunMeta, u32), RecordError> {
    let mut m = RunMeta {
        scene_toml: String::new(),
        scene_name: String::new(),
        kind: String::new(),
        seed: 0,
        version: String::new(),
        every: 1,
        keyframe_every: 1,
    };
    let mut version = 0;
    let mut d = Dec::new(b);
    while let Some((n, v)) = d.field()? {
        match n {
            1 => m.scene_toml = v.as_str("scene_toml")?.to_string(),
            2 => m.scene_name = v.as_str("scene_name")?.to_string(),
            3 => m.kind = v.as_str("kind")?.to_string(),
            4 => m.seed = v.as_u64("seed")?,
            5 => m.version = v.as_str("version")?.to_string(),
            6 => version = u32::try_from(v.as_u64("schema_version")?).unwrap_or(u32::MAX),
            7 => m.every = v.as_u64("every")?,
            8 => m.keyframe_every = v.as_u64("keyframe_every")?,
            _ => {}
        }
    }
    Ok((m, version))
}

pub(super) fn decode_end(b: &[u8]) -> Result<RecordedEnd, RecordError> {
    let mut e = RecordedEnd {
        reason: String::new(),
        detail: String::new(),
        index: 0,
        t: 0.0,
        wall_s: 0.0,
        summary: serde_json::Value::Null,
    };
    let mut d = Dec::new(b);
    while let Some((n, v)) = d.field()? {
        match n {
            1 => e.reason = v.as_str("reason")?.to_string(),
            2 => e.detail = v.as_str("detail")?.to_string(),
            3 => e.index = v.as_u64("index")?,
            4 => e.t = v.as_f64("t")?,
            5 => e.wall_s = v.as_f64("wall_s")?,
            6 => {
                e.summary = serde_json::from_str(v.as_str("summary_json")?)
                    .unwrap_or(serde_json::Value::Null)
            }
            _ => {}
        }
    }
    Ok(e)
}

pub(super) fn meta_from_metadata(
    map: Option<&[(String, String)]>,
) -> Result<(RunMeta, u32), RecordError> {
    let map = map.ok_or_else(|| {
        RecordError::Format("no /run/scene message and no grainline metadata".into())
    })?;
    let get = |k: &str| {
        map.iter()
            .find(|(key, _)| key == k)
            .map(|(_, v)| v.clone())
            .unwrap_or_default()
    };
    let num = |k: &str| {
        get(k)
            .parse::<u64>()
            .map_err(|_| RecordError::Format(format!("metadata `{k}` is not a number")))
    };
    let meta = RunMeta {
        scene_toml: get("scene_toml"),
        scene_name: get("scene_name"),
        kind: get("kind"),
        seed: num("seed")?,
        version: get("version"),
        every: num("every")?,
        keyframe_every: num("keyframe_every")?,
    };
    Ok((meta, num("schema_version")? as u32))
}
