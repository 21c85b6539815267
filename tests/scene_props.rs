//! Property tests of the scene parser: random and mutated TOML and random `--set` values
//! never panic, and whatever validates re-emits to the same scene (the library functions
//! directly, no process; a fixed number of cases, no timing).

use grainline::scene::{self, presets};
use proptest::prelude::*;

/// Pieces a mutation inserts: syntax, keys, extreme numbers.
const TOKENS: &[&str] = &[
    "=",
    "[",
    "]",
    "{",
    "}",
    "\"",
    "'",
    ",",
    ".",
    "\n",
    "#",
    " ",
    "-",
    "+",
    "0",
    "1e300",
    "1e-300",
    "-1",
    "9223372036854775807",
    "18446744073709551615",
    "1e12",
    "nan",
    "inf",
    "-inf",
    "0.0",
    "true",
    "off",
    "on",
    "[effects.gravity]",
    "[observe]",
    "bins = ",
    "grains = ",
    "t_end = ",
    "dt = ",
    "kind = \"gas\"",
    "kind = \"chain\"",
    "[[run]]",
    "1979-05-27",
    "\u{00e9}",
    "snapshots = [1, 2, 3]",
    "\"\"\"",
];

fn texts() -> Vec<&'static str> {
    presets::all().iter().map(|p| p.text).collect()
}

/// One edit of a text: delete a range, insert a token, or duplicate a range.
fn mutate(text: &str, ops: &[(u8, usize, usize, usize)]) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for &(op, a, b, t) in ops {
        let n = s.len().max(1);
        let (i, j) = (a % n, (a % n + b % 40).min(s.len()));
        match op % 3 {
            0 if i < s.len() => {
                s.drain(i..j);
            }
            1 => {
                let tok: Vec<char> = TOKENS[t % TOKENS.len()].chars().collect();
                let at = i.min(s.len());
                s.splice(at..at, tok);
            }
            _ if i < s.len() => {
                let dup: Vec<char> = s[i..j].to_vec();
                s.splice(j..j, dup);
            }
            _ => {}
        }
    }
    s.into_iter().collect()
}

fn key() -> impl Strategy<Value = String> {
    let known: Vec<String> = scene::schema::KEYS
        .iter()
        .map(|k| k.key.to_string())
        .collect();
    prop_oneof![
        4 => proptest::sample::select(known),
        1 => "[a-z_.]{0,24}",
        1 => proptest::sample::select(scene::schema::GROUPS.iter().map(|g| g.to_string()).collect::<Vec<_>>()),
    ]
}

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<i64>().prop_map(|x| x.to_string()),
        any::<u64>().prop_map(|x| x.to_string()),
        any::<f64>().prop_map(|x| format!("{x:e}")),
        (-320i32..320).prop_map(|e| format!("1e{e}")),
        proptest::sample::select(TOKENS.iter().map(|t| t.to_string()).collect::<Vec<_>>()),
        "[ -~]{0,16}",
    ]
}

/// A scene that validates must re-emit to text that validates to the same scene.
fn round_trips(loaded: &scene::Loaded) {
    let text = scene::emit::to_toml(&loaded.scene);
    let again = scene::from_text(&text, "emitted", &loaded.scene.name, &[])
        .unwrap_or_else(|e| panic!("emitted scene refused: {e}\n{text}"));
    assert_eq!(again.scene, loaded.scene, "{text}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn mutated_scene_text_never_panics(
        which in 0usize..64,
        ops in proptest::collection::vec((any::<u8>(), any::<usize>(), any::<usize>(), any::<usize>()), 1..6),
    ) {
        let all = texts();
        let text = mutate(all[which % all.len()], &ops);
        if let Ok(l) = scene::from_text(&text, "m.toml", "m", &[]) {
            round_trips(&l);
        }
    }

    #[test]
    fn random_text_never_panics(text in "[ -~\n]{0,300}") {
        let _ = scene::from_text(&text, "r.toml", "r", &[]);
    }

    #[test]
    fn random_set_values_never_panic(
        base in proptest::sample::select(vec!["chain", "gas"]),
        sets in proptest::collection::vec((key(), value()), 1..5),
    ) {
        let sets: Vec<String> = sets.into_iter().map(|(k, v)| format!("{k}={v}")).collect();
        if let Ok(l) = scene::load(base, &sets) {
            round_trips(&l);
            // The TUI form's path: the same keys rebuilt.
            let _ = scene::rebuild(&l.flat, base, &sets);
        }
    }
}
