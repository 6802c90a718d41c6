#!/usr/bin/env bash
# Issue 31, eighth sitting: the chosen config (labels "mean") at four times the paper's budget on the
# evaluation and held-out demos — final3_80k.sh's runs copied and resumed from 80 to 160 iterations
# (`onedemo experiment` continues seed directories whose config differs only by a larger count).
# A budget row, run whatever it shows: configs/sawyer-reach.toml keeps the paper's 40 iterations.
#   BIN=<onedemo binary> scripts/issue31/final3_160k.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
if [[ ! -d runs/issue31/final3-160k/sawyer-reach-mean ]]; then
  mkdir -p runs/issue31/final3-160k
  cp -r runs/issue31/final3-80k/sawyer-reach-mean runs/issue31/final3-160k/
  find runs/issue31/final3-160k -name .lock -delete
  # The held-out scores are final3.sh's, not the experiment's: rewritten below.
  rm -f runs/issue31/final3-160k/sawyer-reach-mean/heldout-seed-*.txt
fi
ITERATIONS=160 OUT=runs/issue31/final3-160k exec scripts/issue31/final3.sh mean
