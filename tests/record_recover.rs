//! Damage costs only the damaged part: a chunk that fails its CRC or is cut is skipped and
//! named (byte offset, the frames it held), a file without its summary reads from the data
//! section, verify checks every other frame and exits 1 naming what it could not check,
//! `recover` writes a clean copy of the rest, and files rewritten by other MCAP writers
//! (lz4 or uncompressed chunks, with or without message indexes) read and verify. The
//! undamaged file is the truth every count is compared with.

#[path = "support/mock.rs"]
mod mock;

use grainline::record::{Held, Recording, Tail};
use grainline::run::Frame;
use std::collections::HashMap;
use std::path::Path;
use std::process::{Command, Output};

fn grainline(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_grainline"))
        .args(args)
        .output()
        .unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// The keyframes (index, time, state) without their message positions, which a file that
/// lost messages numbers differently.
fn keys(rec: &Recording) -> Vec<(u64, u64, &[u8])> {
    rec.keyframes
        .iter()
        .map(|k| (k.index, k.t.to_bits(), &k.state[..]))
        .collect()
}

fn frames_of(rec: &Recording) -> Vec<Frame> {
    rec.frames().map(Result::unwrap).collect()
}

/// Where the summary section starts (right after Data End), from the footer.
fn summary_start(b: &[u8]) -> usize {
    let n = b.len();
    u64::from_le_bytes(b[n - 28..n - 20].try_into().unwrap()) as usize
}

#[test]
fn a_crc_damaged_chunk_costs_only_its_frames_and_verify_names_them() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("gas.mcap");
    mock::gas_recording(&path);
    let good = Recording::open(&path).unwrap();
    let chunks = good.frame_chunks();
    assert!(chunks.len() >= 4, "{chunks:?}");
    let victim = chunks[2];
    let mut bytes = std::fs::read(&path).unwrap();
    bytes[victim.offset as usize + 200] ^= 0x10;
    let bad = dir.path().join("bad.mcap");
    std::fs::write(&bad, &bytes).unwrap();

    let rec = Recording::open(&bad).unwrap();
    let lost: Vec<_> = rec.damage().iter().filter(|d| d.lost).collect();
    assert_eq!(lost.len(), 1, "{:?}", rec.damage());
    assert_eq!(lost[0].offset, victim.offset);
    assert_eq!(
        lost[0].frames,
        Some(Held {
            first: victim.first,
            last: Some(victim.last),
            count: Some(victim.count),
            exact: true
        })
    );
    // Every other frame, exactly as in the undamaged file.
    let expect: Vec<Frame> = frames_of(&good)
        .into_iter()
        .filter(|f| f.index() < victim.first || f.index() > victim.last)
        .collect();
    assert_eq!(rec.frames.count, good.frames.count - victim.count);
    assert_eq!(frames_of(&rec), expect);
    assert_eq!(keys(&rec), keys(&good));
    assert_eq!(rec.end, good.end);

    let out = grainline(&["verify", bad.to_str().unwrap()]);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains(&format!("steps {}..={}", victim.first, victim.last))
            && err.contains(&format!("byte {}", victim.offset)),
        "{err}"
    );
    let out = grainline(&["verify", "--json", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["ok"], false);
    assert!(v["mismatch"].is_null(), "{v}");
    assert_eq!(v["frames_checked"], good.frames.count - victim.count);
    assert_eq!(
        v["unchecked"],
        serde_json::json!([[victim.first, victim.last]])
    );
    // inspect describes it (exit 0) and says what is missing.
    let out = grainline(&["inspect", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("damaged"),
        "{}",
        text(&out.stdout)
    );
}

#[test]
fn a_cut_inside_a_chunk_reads_up_to_the_last_whole_one() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("gas.mcap");
    mock::gas_recording(&path);
    let good = Recording::open(&path).unwrap();
    let chunks = good.frame_chunks();
    let bytes = std::fs::read(&path).unwrap();
    let cut = chunks[3].offset as usize + 100;
    let bad = dir.path().join("cut.mcap");
    std::fs::write(&bad, &bytes[..cut]).unwrap();

    let rec = Recording::open(&bad).unwrap();
    assert_eq!(rec.tail, Tail::Cut);
    let whole: u64 = chunks[..3].iter().map(|c| c.count).sum();
    assert_eq!(rec.frames.count, whole, "frames recovered");
    assert_eq!(rec.frames.last_index, chunks[2].last);
    assert_eq!(frames_of(&rec)[..], frames_of(&good)[..whole as usize]);
    let d: Vec<_> = rec.damage().iter().filter(|d| d.lost).collect();
    assert_eq!(d.len(), 1, "{:?}", rec.damage());
    assert_eq!((d[0].offset, d[0].bytes), (chunks[3].offset, 100));
    assert_eq!(
        d[0].frames.map(|h| (h.first, h.last)),
        Some((chunks[2].last + 1, None))
    );

    let out = grainline(&["verify", "--json", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["frames_checked"], whole);
    assert!(v["mismatch"].is_null(), "{v}");
}

#[test]
fn a_file_cut_after_its_data_section_reads_every_frame() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("gas.mcap");
    mock::gas_recording(&path);
    let good = Recording::open(&path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let at = summary_start(&bytes);
    assert_eq!(bytes[at - 13], 0x0F, "data end record");
    // Right after Data End (no summary), and right before it.
    for cut in [at, at - 13] {
        let bad = dir.path().join(format!("nosummary-{cut}.mcap"));
        std::fs::write(&bad, &bytes[..cut]).unwrap();
        let rec = Recording::open(&bad).unwrap();
        assert_eq!(
            (rec.finished(), rec.lost_anything()),
            (false, false),
            "{cut}"
        );
        assert_eq!(rec.frames, good.frames, "{cut}");
        assert_eq!(frames_of(&rec), frames_of(&good), "{cut}");
        assert_eq!(rec.end, good.end);
        let out = grainline(&["verify", bad.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(0), "{cut}: {}", text(&out.stderr));
    }
}

#[test]
fn recover_writes_a_clean_finished_copy_and_says_what_it_dropped() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("gas.mcap");
    mock::gas_recording(&path);
    let good = Recording::open(&path).unwrap();
    let chunks = good.frame_chunks();
    let victim = chunks[1];
    let mut bytes = std::fs::read(&path).unwrap();
    bytes[victim.offset as usize + 150] ^= 0x01;
    // And cut inside the summary: no footer either.
    let cut = summary_start(&bytes) + 20;
    let bad = dir.path().join("bad.mcap");
    std::fs::write(&bad, &bytes[..cut]).unwrap();
    let out_path = dir.path().join("fixed.mcap");
    let (b, o) = (bad.to_str().unwrap(), out_path.to_str().unwrap());

    let out = grainline(&["recover", "--json", b, o]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let kept = good.frames.count - victim.count;
    assert_eq!(v["frames"]["count"], kept);
    assert_eq!(v["dropped"].as_array().unwrap().len(), 1, "{v}");
    assert_eq!(v["dropped"][0]["offset"], victim.offset);

    let out = grainline(&["inspect", "--json", o]);
    assert_eq!(out.status.code(), Some(0));
    let i: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        (i["finished"].clone(), i["damaged"].clone()),
        (true.into(), false.into())
    );
    assert_eq!(i["frames"]["count"], kept);
    let out = grainline(&["verify", o]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let copy = Recording::open(&out_path).unwrap();
    assert!(copy.indexed, "the copy has a frame index");
    assert_eq!(frames_of(&copy), frames_of(&Recording::open(&bad).unwrap()));
    assert_eq!((keys(&copy), &copy.end), (keys(&good), &good.end));
    // The independent reader agrees on what the copy holds.
    let data = std::fs::read(&out_path).unwrap();
    let n = mcap::MessageStream::new(&data)
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.channel.topic == "/gas/event")
        .count() as u64;
    assert_eq!(n, kept);

    // Never onto an existing file (the copy is left as it is).
    let before = std::fs::read(&out_path).unwrap();
    let out = grainline(&["recover", b, o]);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(err.contains("exists") && err.lines().count() == 1, "{err}");
    assert_eq!(std::fs::read(&out_path).unwrap(), before);
}

/// The messages of a file per topic, read with the `mcap` crate.
fn topics(path: &Path) -> HashMap<String, u64> {
    let data = std::fs::read(path).unwrap();
    let mut n = HashMap::new();
    for m in mcap::MessageStream::new(&data).unwrap() {
        *n.entry(m.unwrap().channel.topic.clone()).or_default() += 1;
    }
    n
}

#[test]
fn foreign_rewrites_with_lz4_or_no_compression_read_and_verify() {
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    // Written by scripts/foreign-mcap.py (the Python mcap package): see tests/golden/README.md.
    for (name, original) in [
        ("foreign-chain-lz4.mcap", "chain-small-v1.mcap"),
        ("foreign-gas-none.mcap", "gas-small.mcap"),
    ] {
        let path = golden.join(name);
        let rec = Recording::open(&path).unwrap();
        let orig = Recording::open(&golden.join(original)).unwrap();
        assert!(
            rec.finished() && !rec.lost_anything(),
            "{name}: {:?}",
            rec.damage()
        );
        assert_eq!(frames_of(&rec), frames_of(&orig), "{name}");
        assert_eq!(
            (&rec.keyframes, &rec.end),
            (&orig.keyframes, &orig.end),
            "{name}"
        );
        assert_eq!(topics(&path), topics(&golden.join(original)), "{name}");
        let out = grainline(&["verify", path.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(0), "{name}: {}", text(&out.stderr));
    }
}

#[test]
fn files_from_the_mcap_crate_read_whatever_the_compression_and_indexes() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("chain.mcap");
    let good = mock::record(&path, "chain", 20000, 1, 5000);
    for (compression, indexes) in [
        (Some(mcap::Compression::Lz4), true),
        (Some(mcap::Compression::Lz4), false),
        (None, false),
        (Some(mcap::Compression::Zstd), true),
    ] {
        let data = std::fs::read(&path).unwrap();
        let out = dir.path().join(format!("{compression:?}-{indexes}.mcap"));
        let mut w = mcap::WriteOptions::new()
            .compression(compression)
            .chunk_size(Some(64 << 10))
            .emit_message_indexes(indexes)
            .create(std::io::BufWriter::new(
                std::fs::File::create(&out).unwrap(),
            ))
            .unwrap();
        for m in mcap::MessageStream::new(&data).unwrap() {
            w.write(&m.unwrap()).unwrap();
        }
        w.finish().unwrap();
        drop(w);
        let rec = Recording::open(&out).unwrap();
        let what = format!("{compression:?}, message indexes {indexes}");
        assert!(
            rec.finished() && !rec.lost_anything(),
            "{what}: {:?}",
            rec.damage()
        );
        assert_eq!(rec.frames, good.frames, "{what}");
        assert_eq!(frames_of(&rec), frames_of(&good), "{what}");
        assert_eq!(rec.keyframes, good.keyframes, "{what}");
    }
}
