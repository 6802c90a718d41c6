#!/usr/bin/env bash
# Issue 31, seventh sitting: §13.11's choice at twice the paper's budget (80 iterations = 80 000
# steps) on the evaluation demos (seeds 0–4) and the held-out set; `taken` for the hindsight
# baseline on the same B.
#   BIN=<onedemo binary> scripts/issue31/final3_80k.sh [mean|taken ...]   (default: both)
ITERATIONS=80 OUT=runs/issue31/final3-80k exec "$(dirname "$0")/final3.sh" "$@"
