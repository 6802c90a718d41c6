#!/bin/bash
# Issue 24's encoder row in one sitting: criterion's fused encoder forward and forward+backward
# (batch 250, T = 200), then PyTorch's on one thread (scripts/compare_sb3.py), then criterion
# again, so the VM's drift shows. Needs /tmp/sb3venv (torch).
#   scripts/issue24/encoder_sitting.sh > log
set -euo pipefail
cd "$(dirname "$0")/../.."
echo "start $(date -u +%T) HEAD $(git rev-parse --short HEAD)"; uptime
bench() { cargo bench -p onedemo-nn --bench nn --locked -- "encoder_T200/fused/.*/250" 2>&1 | grep -E "^encoder|time:" | grep -v change; }
echo "== criterion, first"; bench
echo "== PyTorch"; /tmp/sb3venv/bin/python scripts/compare_sb3.py --skip-sac --repeats 20 | grep "batch 250"
echo "== criterion, again"; bench
echo "end $(date -u +%T)"
