#!/usr/bin/env bash
# The runs whose outputs a refactoring must leave unchanged: run them with the
# binary before and after (`identical_outputs_runs.sh BINARY OUT_DIR`), then
# `python3 scripts/compare_runs.py BEFORE_DIR AFTER_DIR` (byte-identical, or
# identical except wall-time columns). Run from the repository root. ~10 min.
set -euxo pipefail
B=$1; O=$2
$B train --iterations 3 --set eval_every=1 --out $O/train
$B train --config configs/paper/point-multi-goal.toml --iterations 3 --set eval_every=1 --out $O/train-paper
$B rl --env pendulum --steps 3000 --eval-every 1000 --out $O/rl
$B rl --env point-multi-goal --task 1 --steps 1200 --eval-every 400 --out $O/rl-task
$B train --out $O/default
# Issue 26's components: each explorer and learner variant, small budgets.
$B train --iterations 3 --set eval_every=1 --set explorer=\"goal_sac\" --out $O/goal-sac
$B train --iterations 3 --set eval_every=1 --set explorer=\"latent_sac\" --set loop.normalisation=\"standardise\" --out $O/latent-sac
$B train --iterations 3 --set eval_every=1 --set explorer=\"icm_sac\" --out $O/icm-sac
$B train --iterations 3 --set eval_every=1 --set explorer=\"random\" --out $O/random
$B train --iterations 3 --set eval_every=1 --set explorer=\"random_targets\" --out $O/random-targets
$B train --iterations 3 --set eval_every=1 --set imitation.learner=\"gail\" --out $O/gail
$B train --iterations 3 --set eval_every=1 --set sac.engine=\"burn\" --set imitation.engine=\"burn\" --out $O/burn
# The checkpoint path of each explorer and learner: 2 iterations, then resumed to 3.
for v in sac goal_sac icm_sac random random_targets; do
  $B train --iterations 2 --set eval_every=1 --set explorer=\"$v\" --out $O/resume-$v
  $B train --resume $O/resume-$v --iterations 3
done
$B train --iterations 2 --set eval_every=1 --set explorer=\"latent_sac\" --set loop.normalisation=\"standardise\" --out $O/resume-latent_sac
$B train --resume $O/resume-latent_sac --iterations 3
$B train --iterations 2 --set eval_every=1 --set imitation.learner=\"gail\" --out $O/resume-gail
$B train --resume $O/resume-gail --iterations 3
