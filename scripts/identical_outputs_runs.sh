#!/usr/bin/env bash
# The runs whose outputs a refactoring must leave unchanged: run them with the
# binary before and after (`identical_outputs_runs.sh BINARY OUT_DIR`), then
# `python3 scripts/compare_runs.py BEFORE_DIR AFTER_DIR` (byte-identical, or
# identical except wall-time columns). Run from the repository root. ~5 min.
set -euxo pipefail
B=$1; O=$2
$B train --iterations 3 --set eval_every=1 --out $O/train
$B train --config configs/paper/point-multi-goal.toml --iterations 3 --set eval_every=1 --out $O/train-paper
$B rl --env pendulum --steps 3000 --eval-every 1000 --out $O/rl
$B rl --env point-multi-goal --task 1 --steps 1200 --eval-every 400 --out $O/rl-task
$B train --out $O/default
