#!/usr/bin/env bash
# One variant of issue 31's search, on the validation demos (never the evaluation set):
#   scripts/issue31/run.sh ENV NAME SEED [--set key=value ...]
# Trains into runs/issue31/ENV/NAME-seedSEED (resumes it when a checkpoint is there),
# starting from configs/paper/ENV.toml (what configs/ENV.toml was when the search ran: the same
# keys) with the goal explorer's point-task settings
# (docs/results.md §5) unless the extra --set flags override them.
# BASE=chosen (scripts/issue31/chosen.sh): from the committed choice configs/ENV.toml instead,
# with nothing else set.
set -euo pipefail
env=$1 name=$2 seed=$3; shift 3
bin=${BIN:-target/release/onedemo}
out=runs/issue31/$env/$name-seed$seed
if [[ -f $out/checkpoint/state.json ]]; then
  exec "$bin" train --resume "$out"
fi
if [[ ${BASE:-paper} == chosen ]]; then
  set -- --config "configs/$env.toml" "$@"
else
  set -- --config "configs/paper/$env.toml" \
    --set explorer='"goal_sac"' --set loop.imitation_steps=50 \
    --set goal.deterministic=true --set goal.action_cost=0.1 "$@"
fi
exec "$bin" train --seed "$seed" --out "$out" --set demos="\"assets/demos/validation/$env\"" "$@"
