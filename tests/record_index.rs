//! The frame index of a finished recording: opening through it learns what the checking
//! pass learns; files without one (killed runs, older files) get the checking pass; damage
//! in a frame chunk it let through unread, or an index that lies, is an error once the chunk
//! is streamed, never a mismatch or a panic, and the commands then read the file tolerantly.

#[path = "support/mock.rs"]
mod mock;

use grainline::record::Recording;
use grainline::run::Frame;
use std::path::Path;
use std::process::Command;

fn grainline(args: &[&str], file: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_grainline"))
        .args(args)
        .arg(file)
        .output()
        .unwrap()
}

/// The Data End record's CRC set to 0 ("not computed", which MCAP allows), so that only the
/// chunks' own CRCs guard their bytes.
fn without_data_crc(b: &mut [u8]) {
    let n = b.len();
    let summary_start = u64::from_le_bytes(b[n - 28..n - 20].try_into().unwrap()) as usize;
    assert_eq!(b[summary_start - 13], 0x0F, "data end record");
    b[summary_start - 4..summary_start].fill(0);
}

#[test]
fn the_indexed_open_learns_what_the_checking_pass_learns() {
    let dir = tempfile::tempdir().unwrap();
    for kind in ["chain", "gas"] {
        let path = dir.path().join(format!("{kind}.mcap"));
        mock::record(&path, kind, 30000, 1, 7000);
        let fast = Recording::open(&path).unwrap();
        let full = Recording::open_checked(&path).unwrap();
        assert!(fast.indexed && !full.indexed, "{kind}");
        assert_eq!(fast.frames, full.frames, "{kind}");
        assert_eq!(fast.keyframes, full.keyframes, "{kind}");
        assert_eq!(fast.steers, full.steers, "{kind}");
        assert_eq!(fast.channels, full.channels, "{kind}");
        assert_eq!(fast.end, full.end, "{kind}");
        assert_eq!(fast.meta, full.meta, "{kind}");
        assert_eq!(fast.frame_chunks(), full.frame_chunks(), "{kind}");
        // Keyframes sit in chunks of their own: no chunk of frames crosses one.
        for k in &fast.keyframes {
            assert!(
                fast.frame_chunks()
                    .iter()
                    .all(|c| c.last <= k.index || c.first > k.index),
                "{kind}: keyframe {} inside a chunk of frames",
                k.index
            );
        }
        let a: Vec<Frame> = fast.frames().map(Result::unwrap).collect();
        let b: Vec<Frame> = full.frames().map(Result::unwrap).collect();
        assert_eq!((a.len(), a), (30000, b), "{kind}");
    }
}

#[test]
fn files_without_an_index_get_the_checking_pass() {
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    // Written before the frame-chunk index existed (chain-small.mcap is newer: indexed).
    for name in ["chain-small-v1.mcap", "gas-small.mcap"] {
        let rec = Recording::open(&golden.join(name)).unwrap();
        assert!(rec.finished() && !rec.indexed, "{name}");
    }
}

#[test]
fn a_damaged_frame_chunk_is_found_when_verify_reaches_it() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("gas.mcap");
    mock::gas_recording(&path);
    let good = Recording::open(&path).unwrap();
    let chunks = good.frame_chunks();
    assert!(chunks.len() >= 4, "{chunks:?}");
    let mut bytes = std::fs::read(&path).unwrap();
    without_data_crc(&mut bytes);
    // The CRC-less file is still whole: it verifies.
    let plain = dir.path().join("nocrc.mcap");
    std::fs::write(&plain, &bytes).unwrap();
    let out = grainline(&["verify"], &plain);
    assert_eq!(out.status.code(), Some(0));
    // A flipped bit in the compressed frames of the third chunk of frames.
    let victim = chunks[2];
    bytes[victim.offset as usize + 200] ^= 0x10;
    let bad = dir.path().join("bad.mcap");
    std::fs::write(&bad, &bytes).unwrap();
    let rec = Recording::open(&bad).expect("opening does not inflate frame chunks");
    assert!(rec.indexed);
    let err = rec
        .frames()
        .find_map(Result::err)
        .expect("the damaged chunk fails when read");
    assert!(
        err.to_string()
            .contains(&format!("chunk at byte {}", victim.offset)),
        "{err}"
    );
    // The commands read the file again tolerantly and skip the chunk, naming its frames.
    for (args, code) in [
        (&["verify"][..], 1),
        (&["verify", "--straight"], 1),
        (&["inspect"], 0),
    ] {
        let out = grainline(args, &bad);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{args:?}: {stderr}");
        assert!(
            stderr.contains("is damaged") && stderr.contains(&format!("byte {}", victim.offset)),
            "{args:?}: {stderr}"
        );
        if code == 1 {
            let range = format!("steps {}..={}", victim.first, victim.last);
            assert!(stderr.contains(&range), "{args:?}: {stderr}");
        }
    }
}

#[test]
fn an_index_that_disagrees_with_its_chunk_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("gas.mcap");
    mock::record(&path, "gas", 20000, 1, 5000);
    let c = Recording::open(&path).unwrap().frame_chunks()[1];
    let line = format!(
        "{} {} {} {} {} {}\n",
        c.offset, c.count, c.first, c.last, c.t_first, c.t_last
    );
    let mut bytes = std::fs::read(&path).unwrap();
    let at = bytes
        .windows(line.len())
        .position(|w| w == line.as_bytes())
        .expect("the index line is in the file");
    // The last digit of the chunk's last time: same length, other bits.
    let digit = &mut bytes[at + line.len() - 2];
    *digit = if *digit == b'1' { b'2' } else { b'1' };
    without_data_crc(&mut bytes);
    let bad = dir.path().join("lying.mcap");
    std::fs::write(&bad, &bytes).unwrap();
    let rec = Recording::open(&bad).unwrap();
    let err = rec.frames().find_map(Result::err).expect("an error");
    assert!(err.to_string().contains("indexed with"), "{err}");
    // Read whole, the lying index is not used (and said so); nothing is lost.
    let rec = Recording::open_checked(&bad).unwrap();
    assert!(!rec.lost_anything(), "{:?}", rec.damage());
    assert!(
        rec.damage()
            .iter()
            .any(|d| d.what.contains("grainline.index")),
        "{:?}",
        rec.damage()
    );
    assert_eq!(rec.frames().filter(Result::is_err).count(), 0);
}

#[test]
fn a_damaged_frame_chunk_fails_the_data_crc_and_is_skipped() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("gas.mcap");
    mock::gas_recording(&path);
    let victim = Recording::open(&path).unwrap().frame_chunks()[1];
    let mut bytes = std::fs::read(&path).unwrap();
    // Frame chunk bodies are not loaded when opening from disk; the CRC still reads them.
    bytes[victim.offset as usize + 300] ^= 0x04;
    let bad = dir.path().join("bad.mcap");
    std::fs::write(&bad, &bytes).unwrap();
    // The data CRC fails, so the file is read tolerantly: the chunk is found and skipped.
    let rec = Recording::open(&bad).unwrap();
    assert!(!rec.indexed);
    let lost: Vec<u64> = rec
        .damage()
        .iter()
        .filter(|d| d.lost)
        .map(|d| d.offset)
        .collect();
    assert_eq!(lost, [victim.offset]);
    let out = grainline(&["verify"], &bad);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("damaged"), "{stderr}");
}
