#!/usr/bin/env bash
# Issue 27: crates/onedemo-py/benches/steps.py on two builds of the package in one sitting,
# alternated (old, new, old, new, …) so drift in the VM's speed hits both alike.
#   scripts/issue27/ab_sitting.sh OLD_DIR NEW_DIR [ROUNDS]
# Each DIR holds an importable `onedemo` package (e.g. a wheel unzipped:
#   git worktree add /tmp/wt REV && (cd /tmp/wt && CARGO_TARGET_DIR=$PWD/target maturin build
#   --release -m crates/onedemo-py/Cargo.toml --features python,mujoco --auditwheel skip -o /tmp/whl)
#   && unzip /tmp/whl/onedemo-*.whl -d OLD_DIR).
set -euo pipefail
OLD=$1; NEW=$2; ROUNDS=${3:-3}
for r in $(seq "$ROUNDS"); do
  for side in old new; do
    dir=$OLD; [ "$side" = new ] && dir=$NEW
    echo "## round $r, $side ($dir), $(date -u +%H:%M:%S)"
    (cd /tmp && PYTHONPATH="$dir" python "$OLDPWD/crates/onedemo-py/benches/steps.py" --steps "${STEPS:-5000}" --repeats "${REPEATS:-15}")
  done
done
