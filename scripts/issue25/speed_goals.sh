#!/usr/bin/env bash
# Issue 25, third sitting: the goal explorer on hopper's speed alone (goal.dims = [0]), one
# change each from docs/results.md §15's B (box proposals) and E (buffer proposals: the speed
# curriculum). Validation demos only, as §15. Resumable: a run directory with a checkpoint is
# resumed to its iteration count.
#   STAGE=1: B-speed and E-speed, training seed 100, 150 iterations (two at a time)
#   STAGE=2: B-speed resumed to 300 iterations (in a copy, B-speed-300), and B-speed's setting
#            on training seed 101 (B-speed-s101, 150 iterations)
set -euo pipefail
ONEDEMO=${ONEDEMO:-target/release/onedemo}
O=${O:-runs/issue25/speed}
mkdir -p "$O"
base() { # seed
  echo --env hopper --seed "$1" --set explorer='"goal_sac"' --set eval_every=10 \
    --set checkpoint_every=10 --set demos='"assets/demos/validation/hopper"' \
    --set loop.imitation_steps=100 --set goal.dims='[0]'
}
one() { # name, seed, proposal, iterations
  local dir=$O/$1
  if [ -d "$dir/checkpoint" ]; then
    "$ONEDEMO" train --resume "$dir" --iterations "$4"
  else
    # shellcheck disable=SC2046
    eval "\"$ONEDEMO\" train $(base "$2") --iterations $4 --set goal.proposal='\"$3\"' --out \"$dir\""
  fi
}
case ${STAGE:-1} in
  1) one B-speed 100 box 150 > "$O/B-speed.log" 2>&1 &
     one E-speed 100 buffer 150 > "$O/E-speed.log" 2>&1 & ;;
  2) [ -d "$O/B-speed-300" ] || cp -r "$O/B-speed" "$O/B-speed-300"
     one B-speed-300 100 box 300 > "$O/B-speed-300.log" 2>&1 &
     one B-speed-s101 101 box 150 > "$O/B-speed-s101.log" 2>&1 & ;;
esac
wait
