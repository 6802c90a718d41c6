#!/bin/bash
# Runs every cargo-fuzz target for 10^6 executions (capped at 40 min each),
# one libFuzzer job each, and prints libFuzzer's final stats; logs go to
# ${FUZZ_LOGS:-/tmp/fuzz-logs}/<target>.log. Needs nightly and cargo-fuzz
# (`cargo install cargo-fuzz`) and, for `mjcf`, libmujoco-dev + libclang-dev.
# Usage: scripts/fuzz_all.sh [target ...]   (default: all four)
set -u
cd "$(dirname "$0")/.."
logs=${FUZZ_LOGS:-/tmp/fuzz-logs}
mkdir -p "$logs"
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(demo_json config_toml checkpoint_json mjcf)
for t in "${targets[@]}"; do
  echo "=== $t start $(date -u +%FT%TZ) commit $(git rev-parse --short HEAD)"
  cargo +nightly fuzz run "$t" -s none --features mujoco -- \
    -runs=1000000 -max_total_time=2400 -print_final_stats=1 > "$logs/$t.log" 2>&1
  echo "=== $t rc $? end $(date -u +%FT%TZ)"
  grep -E "stat::number_of_executed_units|DONE|SUMMARY|crash-" "$logs/$t.log" | tail -4
done
# MuJoCo appends its errors to MUJOCO_LOG.TXT in the working directory.
rm -f MUJOCO_LOG.TXT
