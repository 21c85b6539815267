//! How the schema is said to people: what a type accepts, and the closest key to a typo.

use super::{KEYS, Scope, Ty};

impl Ty {
    /// What would be accepted, for messages.
    pub fn accepted(&self) -> String {
        match *self {
            Ty::Float {
                min,
                min_open,
                max,
                max_open,
            } => match (min.is_finite(), max.is_finite()) {
                (true, false) => format!("a number {} {min}", if min_open { ">" } else { "≥" }),
                (true, true) => format!(
                    "a number in {}{min}, {max}{}",
                    if min_open { "(" } else { "[" },
                    if max_open { ")" } else { "]" }
                ),
                _ => "a number".into(),
            },
            Ty::Int { min, max } => format!("a whole number in [{min}, {}]", short_int(max)),
            Ty::Choice(c) => format!("one of: {}", c.join(", ")),
            Ty::Bool => "true or false".into(),
            Ty::FloatList { min, max_len } => {
                format!("a list of at most {max_len} numbers ≥ {min}, e.g. [10.0, 20.0]")
            }
            Ty::Text => "a string".into(),
            Ty::Effect => "a table (on), or off".into(),
        }
    }
}

/// Powers of ten as `1e9` (what a user types), other bounds in full.
fn short_int(x: i64) -> String {
    let digits = x.to_string();
    let zeros = digits.len() - digits.trim_end_matches('0').len();
    if digits.starts_with('1') && zeros == digits.len() - 1 && zeros >= 6 {
        format!("1e{zeros}")
    } else {
        digits
    }
}

/// The closest known key, for "did you mean" hints.
pub fn suggest(unknown: &str, scope: Scope) -> Option<&'static str> {
    KEYS.iter()
        .filter(|k| k.scope == Scope::Both || k.scope == scope)
        .map(|k| (edit_distance(unknown, k.key), k.key))
        .filter(|(d, k)| *d <= 3.max(k.len() / 4))
        .min()
        .map(|(_, k)| k)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != *cb))
                .min(prev[j + 1] + 1)
                .min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}
