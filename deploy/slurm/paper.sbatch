#!/bin/bash
# The paper's experiments (experiments/paper.toml) as a SLURM job array: array task I
# runs shard I of N (run k of the manifest's plan belongs to shard k mod N), 2 cores each,
# into a directory of its own on the shared file system. When all tasks are done:
#
#   onedemo report --manifest experiments/paper.toml --out results/paper results/paper/shard-*
#
# Submit from the repository root, with `onedemo` built once (with `--features mujoco` for
# the MuJoCo entries) and on PATH or in target/release:
#
#   sbatch --array=0-15 deploy/slurm/paper.sbatch            # N = 16 shards
#   ONLY=fig9,fig11 sbatch --array=0-3 deploy/slurm/paper.sbatch
#
# A task that is killed can be resubmitted with the same index: finished runs are re-read,
# unfinished ones resume from their last checkpoint.
#SBATCH --job-name=onedemo-paper
#SBATCH --cpus-per-task=2
#SBATCH --mem=8G
#SBATCH --time=24:00:00
#SBATCH --output=logs/onedemo-paper-%A_%a.out

set -euo pipefail

COUNT="${SLURM_ARRAY_TASK_COUNT:?submit as an array: sbatch --array=0-(N-1) $0}"
INDEX="${SLURM_ARRAY_TASK_ID:?submit as an array}"
OUT="${OUT:-results/paper}"
BIN="${ONEDEMO:-$(command -v onedemo || echo target/release/onedemo)}"
ONLY_ARGS=()
if [[ -n "${ONLY:-}" ]]; then
  ONLY_ARGS=(--only "$ONLY")
fi

mkdir -p "$OUT/shard-$INDEX" logs
exec "$BIN" experiment \
  --manifest experiments/paper.toml \
  "${ONLY_ARGS[@]}" \
  --shard "$INDEX/$COUNT" \
  --threads "${SLURM_CPUS_PER_TASK:-2}" \
  --out "$OUT/shard-$INDEX"
