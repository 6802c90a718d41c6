#!/usr/bin/env bash
# Issue 31, seventh sitting: §13.11's choice at twice the paper's budget (80 iterations = 80 000
# steps) on the evaluation demos (seeds 0–4) and the held-out set; then the taken actions at the
# same budget for the hindsight baseline on the same B.
#   BIN=<onedemo binary> scripts/issue31/final3_80k.sh [mean|taken ...]
set -euo pipefail
bin=${BIN:-target/release/onedemo}
out=runs/issue31/final3-80k
for v in "${@:-mean taken}"; do
  for v1 in $v; do
    "$bin" experiment --config configs/sawyer-reach.toml --seeds 5 --threads 2 --iterations 80 \
      --set goal.labels="\"$v1\"" --out "$out/sawyer-reach-$v1"
    for k in 0 1 2 3 4; do
      "$bin" eval --run "$out/sawyer-reach-$v1/seed-$k" --demo-dir assets/demos/heldout/sawyer-reach \
        > "$out/sawyer-reach-$v1/heldout-seed-$k.txt"
    done
  done
done
