#!/bin/bash
# grainline sweep of gas-m-3-6: 3 points x 2 seeds, one array task per point.
# Submit: sbatch THIS_FILE   Then: grainline sweep --merge OUT
#SBATCH --job-name=grainline-gas-m-3-6
#SBATCH --array=0-2
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
# SIGTERM two minutes before the wall-time kill: running tasks stop at a step boundary
# and finish their files; an interrupted point is simply rerun on resubmission.
#SBATCH --signal=B:TERM@120
#SBATCH --output=OUT/slurm-%A_%a.log
set -euo pipefail
exec GRAINLINE sweep gas-m-3-6 --set run.t_end=100 --vary gas.grains+gas.length=10,20,30 --seeds 2 --base-seed 1 --out OUT --jobs "${SLURM_CPUS_PER_TASK:-1}" --task "$SLURM_ARRAY_TASK_ID"
