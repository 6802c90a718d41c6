#!/usr/bin/env bash
# Issue 24: the summary rows of docs/results.md that were still burn's, re-measured on the fused
# default (5 seeds, 2 runs at a time). reacher v1 and sawyer-reach v1 cannot be re-run: those env
# versions no longer exist (docs/results.md §13.3, §14). Resumable: a finished experiment is skipped.
set -euo pipefail
ONEDEMO=${ONEDEMO:-target/release/onedemo}
O=${O:-runs/exp24/headline-rest}
mkdir -p "$O"
run() { # name, then the experiment's arguments
  local name=$1; shift
  if [ -f "$O/$name/summary.json" ] || [ -f "$O/$name/DONE" ]; then echo "skip $name"; return; fi
  local t0=$(date +%s)
  "$ONEDEMO" experiment "$@" --seeds 5 --threads 2 --out "$O/$name"
  echo "$name: $(( $(date +%s) - t0 )) s" | tee -a "$O/wall.txt"
  touch "$O/$name/DONE"
}
run point-multi-goal-random-targets --env point-multi-goal --iterations 400 --set explorer=random_targets \
  --set eval_every=50 --set checkpoint_every=100
run point-chase-random-targets --env point-chase --iterations 400 --set explorer=random_targets \
  --set eval_every=50 --set checkpoint_every=100
run point-multi-goal-alpha0.1 --env point-multi-goal --config configs/paper/point-multi-goal.toml \
  --set 'sac.temperature={mode="fixed", alpha=0.1}'
run sawyer-pick-sac --config configs/sawyer-pick.toml
X=(--set explorer='"goal_sac"' --set loop.imitation_steps=50 --set goal.deterministic=true --set goal.action_cost=0.1)
run sawyer-pick-goal-sac --config configs/sawyer-pick.toml "${X[@]}"
