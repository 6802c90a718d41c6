#!/usr/bin/env bash
# Issue 30: one film strip per task for docs/results.md — the task's default
# config (configs/<env>.toml, built in; cylinder: the paper's defaults), seed 0,
# trained at its configured budget, then `onedemo imitate --video --strip 8` on
# the committed demo_000 of the task. Resumable: a task whose strip exists is skipped,
# an interrupted run is resumed.
# Usage: scripts/issue30/strips.sh OUT_DIR [ENV...]   (binary: target/release/onedemo, feature mujoco)
set -euo pipefail
out=${1:?usage: strips.sh OUT_DIR [ENV...]}
shift
envs=("$@")
[ ${#envs[@]} -gt 0 ] || envs=(point-multi-goal point-chase cylinder reacher sawyer-reach sawyer-pick hopper)
bin=${ONEDEMO:-target/release/onedemo}
mkdir -p "$out"
for env in "${envs[@]}"; do
  run="$out/runs/$env"
  film="$out/$env"
  if [ -s "$film/demo_vs_imitation_strip.png" ]; then echo "$env: done"; continue; fi
  start=$(date +%s)
  if [ -d "$run/checkpoint" ]; then
    "$bin" train --resume "$run" > "$out/$env.train.log" 2>&1
  else
    "$bin" train --env "$env" --seed 0 --out "$run" > "$out/$env.train.log" 2>&1
  fi
  rm -rf "$film"
  "$bin" imitate --run "$run" --demo "assets/demos/$env/demo_000.json" --episodes 5 \
    --out "$film" --video --strip 8 > "$out/$env.imitate.log" 2>&1
  echo "$env: $(( $(date +%s) - start )) s; $(grep 'imitation: mean' "$out/$env.imitate.log")"
done
