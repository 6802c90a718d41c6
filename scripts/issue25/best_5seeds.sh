#!/usr/bin/env bash
# Issue 25, sixth sitting: L-mean (X-1d-b0.1 with metra.labels = "mean", 150 iterations) on
# training seeds 100-104, each trained on the validation demos. For each seed, the checkpoint of
# its best validation record (early stopping, docs/evaluation.md § the best checkpoint) and its
# final checkpoint are scored once on the held-out demos; the table is
# scripts/issue25/best_table.py's. Checkpoints: seed 100's best is L-mean-r70 (the reproduced
# run to its best iteration, §15.3), seed 101's is L-mean-s101-best/best (STAGE=9 of metra.sh),
# seeds 102-104's are snapshots (snapshots.sh).
set -euo pipefail
ONEDEMO=${ONEDEMO:-target/release/onedemo}
M=runs/issue25/metra
OUT=${OUT:-$M/heldout-5seeds}
HELD=assets/demos/heldout/hopper
mkdir -p "$OUT"
best_it() { python3 -c "
import csv,sys
r=list(csv.DictReader(open(sys.argv[1])))
b=max(range(len(r)),key=lambda i:(float(r[i]['one_demo']),-i))
print(r[b]['iteration'])" "$1"; }
ev() { # name, run dir, extra args
  local name=$1 dir=$2; shift 2
  if [ ! -s "$OUT/$name.txt" ]; then
    "$ONEDEMO" eval --run "$dir" --demo-dir "$HELD" "$@" > "$OUT/$name.txt.tmp"
    mv "$OUT/$name.txt.tmp" "$OUT/$name.txt"
  fi
}
# Only finished runs: a run still training has a checkpoint, a best/ and snapshots of its own
# that are not yet its final ones. Seeds to score: the arguments (default 100-104).
finished() {
  if [ -e "$M/$1/.lock" ] && ! flock -n "$M/$1/.lock" true 2>/dev/null; then
    echo "$M/$1 is still training" >&2; exit 1
  fi
}
for s in "${@:-100 101 102 103 104}"; do
  for seed in $s; do
    case $seed in
      100) finished L-mean; ev best-100 "$M/L-mean-r70"; ev final-100 "$M/L-mean" ;;
      101) finished L-mean-s101; finished L-mean-s101-best
           ev best-101 "$M/L-mean-s101-best" --best; ev final-101 "$M/L-mean-s101" ;;
      *) finished "L-mean-s$seed"
         it=$(best_it "$M/L-mean-s$seed/metrics.csv")
         ev "best-$seed" "$M/L-mean-s$seed.snapshots/it-$it"; ev "final-$seed" "$M/L-mean-s$seed" ;;
    esac
  done
done
