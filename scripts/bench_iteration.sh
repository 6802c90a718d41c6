#!/usr/bin/env bash
# Whole-process timing of One-Demo's outer iteration on point-multi-goal
# (docs/benchmarks.md): 3 runs of 5 iterations (10 000 env steps each, one
# evaluation at the end), each phase's wall time from metrics.csv.
# Usage: scripts/bench_iteration.sh [path/to/onedemo [--set key=value ...]]
# (the --set arguments select a variant: explorer, reward, ...).
set -euo pipefail
bin=${1:-./target/release/onedemo}
shift || true
tmp=$(mktemp -d)
for i in 1 2 3; do
  start=$(date +%s.%N)
  "$bin" train --iterations 5 --set eval_every=5 "$@" --out "$tmp/run$i" > /dev/null
  end=$(date +%s.%N)
  # Columns: t_collect, t_imitate, t_relabel, t_explore (the last four).
  tail -1 "$tmp/run$i/metrics.csv" | awk -F, -v wall="$(echo "$end - $start" | bc)" '{
    n = NF; c = $(n-3); m = $(n-2); r = $(n-1); e = $n; t = c + m + r + e;
    printf "run: process %.1f s; 5 iterations %.2f s = %.3f s/iteration; collect %.1f%%, imitate %.1f%%, relabel %.1f%%, SAC %.1f%%\n",
      wall, t, t / 5, 100 * c / t, 100 * m / t, 100 * r / t, 100 * e / t }'
done
rm -rf "$tmp"
