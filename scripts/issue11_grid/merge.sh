#!/bin/bash
# merge per-seed job dirs (and for chase, the 2-seed dirs of §10.4) into one 5-seed experiment dir and summarise
# usage: merge.sh ENV NAME SETARG
cd /work/main
env=$1; name=$2; set=$3
short=$([ $env = point-chase ] && echo chase || echo pmg)
out=runs/exp/$short-$name-5
mkdir -p $out
for s in 0 1 2 3 4; do
  if [ ! -d $out/seed-$s ]; then
    if [ -d runs/exp/jobs/$env-$name-s$s/seed-$s ]; then cp -r runs/exp/jobs/$env-$name-s$s/seed-$s $out/;
    elif [ -d runs/exp/$short-$name/seed-$s ]; then cp -r runs/exp/$short-$name/seed-$s $out/; fi
  fi
done
/tmp/onedemo-pc80 experiment --config configs/paper/$env.toml --seeds 5 --threads 1 --set "$set" --out $out 2>&1 | tail -3
