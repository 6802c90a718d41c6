#!/bin/bash
# Issue 24: the fused engines before and after commit 05abdda (fused/simd.rs), one sitting:
# criterion (encoder forward and forward+backward at batch 250, T = 200; Sac::update and a
# training episode, fused engine), PyTorch's encoder (scripts/compare_sb3.py --skip-sac), and
# the default `onedemo train` whole process, old and new binaries alternated.
#   scripts/issue24/simd_sitting.sh OLD_COMMIT OLD_BINARY NEW_BINARY > log
# OLD_COMMIT's crates/onedemo-nn/src/fused is checked out for the "before" benches, then
# HEAD's restored. Needs /tmp/sb3venv (compare_sb3.py's torch).
set -euo pipefail
old=$1; old_bin=$2; new_bin=$3
cd "$(dirname "$0")/../.."
echo "start $(date -u +%T) HEAD $(git rev-parse --short HEAD), before = $old's fused/"; uptime
benches() {
  cargo bench -p onedemo-nn --bench nn --locked -- "encoder_T200/fused/.*/250" 2>&1 | grep -E "^encoder|time:" | grep -v change -A0
  cargo bench -p onedemo-sac --bench sac --locked -- "fused" 2>&1 | grep -E "^(sac|rl)_|time:"
}
git checkout "$old" -- crates/onedemo-nn/src/fused
trap 'git checkout HEAD -- crates/onedemo-nn/src/fused' EXIT
echo "== before"; benches
git checkout HEAD -- crates/onedemo-nn/src/fused
echo "== after"; benches
echo "== PyTorch"; /tmp/sb3venv/bin/python scripts/compare_sb3.py --skip-sac --repeats 20 | grep "batch 250"
d=$(mktemp -d)
for r in 1 2; do
  for which in old new; do
    bin=$old_bin; [ $which = new ] && bin=$new_bin
    s=$(date +%s.%N); "$bin" train --out "$d/$which-$r" > /dev/null 2>&1; e=$(date +%s.%N)
    echo "default train, $which, round $r: $(echo "$e - $s" | bc) s"
  done
done
cmp <(cut -d, -f1,2,4-30 "$d/old-1/metrics.csv") <(cut -d, -f1,2,4-30 "$d/new-1/metrics.csv") && echo "metrics.csv: old and new equal (wall times aside)"
echo "end $(date -u +%T)"
