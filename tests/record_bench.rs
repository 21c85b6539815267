//! Recording overhead measured in-process (ignored by default; `scripts/bench-record.sh`
//! measures the same through the binary): median wall time with and without the MCAP sink.

use grainline::record::McapSink;
use grainline::run::{Controller, RunMeta, SinkRole, engines};
use grainline::scene;
use std::time::Instant;

fn once(spec: &str, sets: &[String], record: Option<&std::path::Path>) -> (f64, u64) {
    let s = scene::load(spec, sets).unwrap().scene;
    let m = RunMeta {
        scene_toml: scene::emit::to_toml(&s),
        scene_name: s.name.clone(),
        kind: s.kind().to_string(),
        seed: s.run.seed,
        version: "bench".into(),
        every: s.record.every,
        keyframe_every: s.record.keyframe_every,
    };
    let mut c = Controller::new(engines::build(&s).unwrap(), m.clone());
    if let Some(p) = record {
        c.add_sink(
            Box::new(McapSink::create(p, &m).unwrap()),
            SinkRole::Recording,
        );
    }
    let t0 = Instant::now();
    let end = c.run(None, None);
    (t0.elapsed().as_secs_f64(), end.index)
}

#[test]
#[ignore]
fn recording_overhead() {
    let spec = std::env::var("BENCH_SCENE").unwrap_or_else(|_| "gas-m-3-6".into());
    let sets: Vec<String> = std::env::var("BENCH_SETS")
        .unwrap_or_else(|_| "run.collisions=2000000".into())
        .split_whitespace()
        .map(String::from)
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bench.mcap");
    let (mut off, mut on) = (Vec::new(), Vec::new());
    let mut steps = 0;
    for _ in 0..3 {
        off.push(once(&spec, &sets, None).0);
        let (t, n) = once(&spec, &sets, Some(&path));
        on.push(t);
        steps = n;
    }
    off.sort_by(f64::total_cmp);
    on.sort_by(f64::total_cmp);
    let bytes = std::fs::metadata(&path).unwrap().len();
    println!(
        "{{\"scene\":\"{spec}\",\"steps\":{steps},\"off_s\":{:.3},\"on_s\":{:.3},\"overhead\":{:.3},\"bytes_per_step\":{:.2}}}",
        off[1],
        on[1],
        on[1] / off[1] - 1.0,
        bytes as f64 / steps as f64
    );
}
