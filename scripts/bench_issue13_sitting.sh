#!/bin/bash
# issue 13: every row of the table in one sitting, nothing else running
cd /work/main
echo "start $(date -u +%T) commit $(git rev-parse --short HEAD)"; uptime
target/release/deps/sac-558313dab6367920 --bench 2>&1 | grep -E "^[a-z_]+.*|time:" | grep -B1 "time:" | grep -v "^--"
target/release/deps/nn-c0c62b11848cffbd --bench "encoder_T200/(flex|fused)/.*/250|imitation_step" 2>&1 | grep -E "^(encoder|imitation)|time:"
target/release/deps/diversity-effc8e10fb009eef --bench "sufficient_stats/1000" 2>&1 | grep -E "^diversity|time:"
/work/sb3venv/bin/python scripts/compare_sb3.py --steps 5000 --repeats 20
echo "iteration, default (burn, burn)"; scripts/bench_iteration.sh target/release/onedemo
echo "iteration, fused SAC, fused imitation"; scripts/bench_iteration.sh target/release/onedemo --set sac.engine='"fused"' --set imitation.engine='"fused"'
echo "end $(date -u +%T)"
