#!/usr/bin/env bash
# Issue 31, seventh sitting: the choice of §13.11 (configs/sawyer-reach.toml, goal.labels = "mean")
# scored once on the evaluation demos (seeds 0–4) and the held-out set, beside the previous choice
# (the same config with the taken actions, i.e. §13.9's) in the same sitting and binary.
#   BIN=<onedemo binary> scripts/issue31/final3.sh [mean|taken ...]   (default: both)
# ITERATIONS (default: the config's 40) and OUT (default runs/issue31/final3) for other budgets
# (scripts/issue31/final3_80k.sh).
set -euo pipefail
bin=${BIN:-target/release/onedemo}
out=${OUT:-runs/issue31/final3}
iterations=()
[[ -n ${ITERATIONS:-} ]] && iterations=(--iterations "$ITERATIONS")
variants=("$@")
[[ ${#variants[@]} -eq 0 ]] && variants=(mean taken)
for v in "${variants[@]}"; do
  "$bin" experiment --config configs/sawyer-reach.toml --seeds 5 --threads 2 "${iterations[@]}" \
    --set goal.labels="\"$v\"" --out "$out/sawyer-reach-$v"
  for k in 0 1 2 3 4; do
    "$bin" eval --run "$out/sawyer-reach-$v/seed-$k" --demo-dir assets/demos/heldout/sawyer-reach \
      > "$out/sawyer-reach-$v/heldout-seed-$k.txt"
  done
done
