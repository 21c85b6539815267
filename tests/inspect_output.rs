//! What `inspect` prints about a file: numbers exactly as stored (the JSON of a run's
//! summary is parsed with an exact float round trip), and an unreadable path said once.

#[path = "support/mock.rs"]
mod mock;

use std::path::Path;
use std::process::Command;

#[test]
fn inspect_of_a_missing_file_says_so_once() {
    let out = Command::new(env!("CARGO_BIN_EXE_grainline"))
        .args(["inspect", "nosuch.mcap"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(err.lines().count(), 1, "{err}");
    assert_eq!(err.matches("No such file").count(), 1, "{err}");
    assert!(err.contains("nosuch.mcap"), "{err}");
}

/// The `/run/end` summary JSON as stored, read with the `mcap` crate (protobuf field 6).
fn stored_summary(path: &Path) -> String {
    let data = std::fs::read(path).unwrap();
    let m = mcap::MessageStream::new(&data)
        .unwrap()
        .map(Result::unwrap)
        .find(|m| m.channel.topic == "/run/end")
        .expect("an end record");
    let (b, mut i) = (&m.data[..], 0);
    let varint = |i: &mut usize| {
        let mut v = 0u64;
        for s in 0.. {
            let byte = b[*i];
            *i += 1;
            v |= u64::from(byte & 0x7f) << (7 * s);
            if byte < 0x80 {
                break;
            }
        }
        v
    };
    while i < b.len() {
        let key = varint(&mut i);
        match key & 7 {
            0 => {
                varint(&mut i);
            }
            1 => i += 8,
            2 => {
                let n = varint(&mut i) as usize;
                if key >> 3 == 6 {
                    return String::from_utf8(b[i..i + n].to_vec()).unwrap();
                }
                i += n;
            }
            w => panic!("wire type {w}"),
        }
    }
    panic!("no summary field");
}

/// The number tokens of a JSON text, in order.
fn numbers(s: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut in_str = false;
    for c in s.chars() {
        if c == '"' {
            in_str = !in_str;
        }
        if !in_str && (c.is_ascii_digit() || "+-.eE".contains(c)) {
            cur.push(c);
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    out
}

#[test]
fn inspect_json_keeps_every_digit_of_the_stored_numbers() {
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    let mut seen = 0;
    for name in ["chain-small.mcap", "gas-small.mcap"] {
        let path = golden.join(name);
        let stored = stored_summary(&path);
        let out = mock::grainline_ok(["inspect", "--json", path.to_str().unwrap()]);
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        // The summary as inspect printed it: compact, to compare token by token.
        let printed = serde_json::to_string(&v["end"]["summary"]).unwrap();
        let (mut a, mut b) = (numbers(&stored), numbers(&printed));
        // Key order may differ (a struct's fields vs a sorted map): compare as multisets.
        a.sort();
        b.sort();
        assert!(a.len() > 10, "{name}: {stored}");
        assert_eq!(a, b, "{name}");
        seen += a.len();
    }
    assert!(seen > 20);
}
