#!/bin/bash
# issue 11: the §5.4/§10.4 one-change grid to 5 seeds + kNN with symmetric KL / Euclidean. binary 9808d9b (/tmp/onedemo-pc80)
cd /work/main
B=/tmp/onedemo-pc80
job() { # env name seed setargs...
  env=$1; name=$2; seed=$3; shift 3
  d=runs/exp/jobs/$env-$name-s$seed
  s=$(date +%s)
  $B experiment --config configs/paper/$env.toml --seeds 1 --first-seed $seed --threads 1 "$@" --out $d > $d.log 2>&1
  echo "$(date +%T) $env $name seed $seed rc=$? $(( $(date +%s) - s )) s"
}
export -f job; export B
{
for v in "knn-symkl|loop.reward={kind=\"knn\",k=12,distance=\"symmetric_kl\"}" "knn-euclid|loop.reward={kind=\"knn\",k=12,distance=\"euclidean\"}"; do
  for s in 0 1 2 3 4; do echo "point-multi-goal|$v|$s"; done; done
for v in "knn-kl|loop.reward={kind=\"knn\",k=12,distance=\"kl\"}" "prefix-kl|loop.reward={kind=\"prefix_kl\"}" "time-fraction|time_fraction=true" "new-trajectories|loop.comparison=new_trajectories" "standardise|loop.normalisation=standardise" "reward-steps-20|loop.reward_steps=20"; do
  for s in 2 3 4; do echo "point-chase|$v|$s"; done; done
for v in "knn-symkl|loop.reward={kind=\"knn\",k=12,distance=\"symmetric_kl\"}" "knn-euclid|loop.reward={kind=\"knn\",k=12,distance=\"euclidean\"}"; do
  for s in 0 1 2 3 4; do echo "point-chase|$v|$s"; done; done
for s in 0 1 2 3 4; do echo "point-multi-goal|reward-steps-20|loop.reward_steps=20|$s"; done
for v in "knn-kl|loop.reward={kind=\"knn\",k=12,distance=\"kl\"}" "prefix-kl|loop.reward={kind=\"prefix_kl\"}" "time-fraction|time_fraction=true" "new-trajectories|loop.comparison=new_trajectories" "standardise|loop.normalisation=standardise"; do
  for s in 2 3 4; do echo "point-multi-goal|$v|$s"; done; done
} | while IFS='|' read env name set seed; do printf '%s\0%s\0%s\0--set\0%s\0' "$env" "$name" "$seed" "$set"; done | xargs -0 -n5 -P2 bash -c 'job "$@"' _
echo "$(date +%T) all done"
