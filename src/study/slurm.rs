//! A SLURM job-array script for a sweep: one array task per point, each writing its own
//! result files into the shared folder; `grainline sweep --merge DIR` joins them.

use super::plan::Plan;
use std::path::Path;

/// Quote for a POSIX shell.
pub fn sh_quote(s: &str) -> String {
    if !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c))
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// The sbatch script text. `exe` is the grainline binary the tasks run; `out` the folder.
pub fn script(plan: &Plan, exe: &Path, out: &Path, time_limit: &str) -> String {
    let n = plan.points().len();
    let mut cmd = vec![
        sh_quote(&exe.display().to_string()),
        "sweep".into(),
        sh_quote(&plan.scene),
    ];
    for s in &plan.sets {
        cmd.push("--set".into());
        cmd.push(sh_quote(s));
    }
    for a in &plan.axes {
        cmd.push("--vary".into());
        cmd.push(sh_quote(&format!(
            "{}={}",
            a.keys.join("+"),
            a.values.join(",")
        )));
    }
    cmd.extend([
        "--seeds".into(),
        plan.seeds.to_string(),
        "--base-seed".into(),
        plan.base_seed.to_string(),
        "--out".into(),
        sh_quote(&out.display().to_string()),
        "--jobs".into(),
        "\"${SLURM_CPUS_PER_TASK:-1}\"".into(),
        "--task".into(),
        "\"$SLURM_ARRAY_TASK_ID\"".into(),
    ]);
    let name: String = plan
        .scene
        .chars()
        .filter(|c| c.is_ascii_alphanumeric() || *c == '-')
        .take(40)
        .collect();
    format!(
        "#!/bin/bash\n\
         # grainline sweep of {scene}: {n} points x {seeds} seeds, one array task per point.\n\
         # Submit: sbatch THIS_FILE   Then: grainline sweep --merge {out}\n\
         #SBATCH --job-name=grainline-{name}\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --time={time_limit}\n\
         # SIGTERM two minutes before the wall-time kill: running tasks stop at a step boundary\n\
         # and finish their files; an interrupted point is simply rerun on resubmission.\n\
         #SBATCH --signal=B:TERM@120\n\
         #SBATCH --output={out_q}/slurm-%A_%a.log\n\
         set -euo pipefail\n\
         exec {cmd}\n",
        scene = plan.scene,
        seeds = plan.seeds,
        out = out.display(),
        out_q = out.display(),
        last = n.saturating_sub(1),
        cmd = cmd.join(" "),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoting() {
        assert_eq!(sh_quote("chain.b=4"), "chain.b=4");
        assert_eq!(sh_quote("a b"), "'a b'");
        assert_eq!(sh_quote("it's"), "'it'\\''s'");
    }
}
