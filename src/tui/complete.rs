//! The `o` prompt's help: the recordings under sessions/runs (newest first) and Tab
//! completion of scene files, recordings and folders.

use std::path::Path;

/// Where runs record by default.
pub const RUNS: &str = "sessions/runs";

/// `.mcap` files in `dir`, newest first (by modification time), as paths under it.
pub fn recordings(dir: &Path) -> Vec<String> {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut v: Vec<(std::time::SystemTime, String)> = rd
        .filter_map(|e| e.ok())
        .filter(|e| e.path().extension().is_some_and(|x| x == "mcap"))
        .map(|e| {
            let t = e.metadata().and_then(|m| m.modified());
            (
                t.unwrap_or(std::time::UNIX_EPOCH),
                e.path().display().to_string(),
            )
        })
        .collect();
    v.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
    v.into_iter().map(|x| x.1).collect()
}

/// The line shown when the prompt opens: the newest recordings, or how to find them.
pub fn listing() -> String {
    let recs = recordings(Path::new(RUNS));
    if recs.is_empty() {
        return format!("no recordings in {RUNS}/ yet · Tab completes a path");
    }
    let names: Vec<String> = recs
        .iter()
        .take(6)
        .map(|p| p.rsplit('/').next().unwrap_or(p).to_string())
        .collect();
    format!(
        "{} in {RUNS}/, newest: {} · Tab completes",
        plural(recs.len(), "recording"),
        names.join("  ")
    )
}

fn plural(n: usize, what: &str) -> String {
    if n == 1 {
        format!("1 {what}")
    } else {
        format!("{n} {what}s")
    }
}

/// Complete `text` (a path being typed): folders, `.toml` and `.mcap` files that start with
/// it. Returns the new text and what matched (to list when there is more than one).
/// An empty text starts at sessions/runs/.
pub fn complete(text: &str) -> (String, Vec<String>) {
    if text.is_empty() {
        return (format!("{RUNS}/"), recordings(Path::new(RUNS)));
    }
    let (dir, prefix) = match text.rfind('/') {
        Some(i) => (&text[..=i], &text[i + 1..]),
        None => ("", text),
    };
    let read = if dir.is_empty() { "." } else { dir };
    let Ok(rd) = std::fs::read_dir(read) else {
        return (text.to_string(), Vec::new());
    };
    let mut names: Vec<String> = rd
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let is_dir = e.file_type().is_ok_and(|t| t.is_dir());
            let fits = name.starts_with(prefix)
                && (is_dir || name.ends_with(".toml") || name.ends_with(".mcap"))
                && (!name.starts_with('.') || prefix.starts_with('.'));
            fits.then(|| if is_dir { format!("{name}/") } else { name })
        })
        .collect();
    names.sort();
    match names.as_slice() {
        [] => (text.to_string(), names),
        [one] => (format!("{dir}{one}"), names),
        many => {
            let common = many.iter().skip(1).fold(many[0].clone(), |acc, n| {
                acc.chars()
                    .zip(n.chars())
                    .take_while(|(a, b)| a == b)
                    .map(|(a, _)| a)
                    .collect()
            });
            (format!("{dir}{common}"), names)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn completes_a_unique_file_and_the_common_prefix() {
        let d = tempfile::tempdir().unwrap();
        for f in ["run-a1.mcap", "run-a2.mcap", "scene.toml", "notes.txt"] {
            std::fs::write(d.path().join(f), "").unwrap();
        }
        let base = format!("{}/", d.path().display());
        let (t, m) = complete(&format!("{base}sc"));
        assert_eq!((t, m.len()), (format!("{base}scene.toml"), 1));
        let (t, m) = complete(&format!("{base}run"));
        assert_eq!(t, format!("{base}run-a"));
        assert_eq!(m, ["run-a1.mcap", "run-a2.mcap"]);
        assert!(complete(&format!("{base}no")).1.is_empty());
        assert_eq!(recordings(d.path()).len(), 2);
    }
}
