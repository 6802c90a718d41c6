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
#   mkdir -p logs                                           # SLURM opens the log before the script runs
#   sbatch --array=0-15 deploy/slurm/paper.sbatch            # N = 16 shards
#   ONLY=fig9,fig11 sbatch --array=0-3 deploy/slurm/paper.sbatch
#
# A task that is killed can be resubmitted with the same index: finished runs are re-read,
# unfinished ones resume from their last checkpoint. A resubmitted subset is a smaller array,
# so say how many shards the plan was cut into:
#
#   SHARDS=16 sbatch --array=5 deploy/slurm/paper.sbatch
#
# Environment (all optional): MANIFEST (default experiments/paper.toml), OUT (results/paper),
# ONLY (entries), SHARDS (N; default the array's size), ONEDEMO (the binary), ONEDEMO_ARGS (more
# `onedemo experiment` flags, e.g. "--smoke" or "--only-env point-multi-goal").
# deploy/slurm/local-cluster.sh runs this file through a one-node SLURM (issue 28).
#SBATCH --job-name=onedemo-paper
#SBATCH --cpus-per-task=2
#SBATCH --mem=8G
#SBATCH --time=24:00:00
#SBATCH --output=logs/onedemo-paper-%A_%a.out

set -euo pipefail

INDEX="${SLURM_ARRAY_TASK_ID:?submit as an array: sbatch --array=0-(N-1) $0}"
COUNT="${SHARDS:-${SLURM_ARRAY_TASK_COUNT:?submit as an array}}"
OUT="${OUT:-results/paper}"
MANIFEST="${MANIFEST:-experiments/paper.toml}"
read -r -a EXTRA_ARGS <<< "${ONEDEMO_ARGS:-}"
BIN="${ONEDEMO:-$(command -v onedemo || echo target/release/onedemo)}"
ONLY_ARGS=()
if [[ -n "${ONLY:-}" ]]; then
  ONLY_ARGS=(--only "$ONLY")
fi

if ((INDEX >= COUNT)); then
  echo "array index $INDEX is not below the shard count $COUNT (set SHARDS=N when resubmitting a subset)" >&2
  exit 2
fi

mkdir -p "$OUT/shard-$INDEX"
echo "onedemo-paper: shard $INDEX/$COUNT of $MANIFEST into $OUT/shard-$INDEX on $(hostname)"
exec "$BIN" experiment \
  --manifest "$MANIFEST" \
  "${ONLY_ARGS[@]}" \
  "${EXTRA_ARGS[@]}" \
  --shard "$INDEX/$COUNT" \
  --threads "${SLURM_CPUS_PER_TASK:-2}" \
  --out "$OUT/shard-$INDEX"
