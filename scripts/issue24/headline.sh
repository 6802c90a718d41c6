#!/usr/bin/env bash
# Issue 24: the summary rows re-measured on the new default (docs/results.md, Summary), then
# `onedemo experiment --threads 2` against --threads 1 on the same 4 seeds (docs/benchmarks.md).
set -euo pipefail
ONEDEMO=${ONEDEMO:-target/release/onedemo}
O=${O:-runs/exp24/headline}
mkdir -p "$O"
"$ONEDEMO" experiment --env point-chase --seeds 5 --threads 2 --out "$O/point-chase-default"
"$ONEDEMO" experiment --env point-multi-goal --config configs/paper/point-multi-goal.toml --seeds 5 --threads 2 --out "$O/point-multi-goal-paper"
"$ONEDEMO" experiment --env point-chase --config configs/paper/point-chase.toml --seeds 5 --threads 2 --out "$O/point-chase-paper"
/usr/bin/time -f "threads 2: %e s" "$ONEDEMO" experiment --env point-multi-goal --seeds 4 --threads 2 --out "$O/threads2"
/usr/bin/time -f "threads 1: %e s" "$ONEDEMO" experiment --env point-multi-goal --seeds 4 --threads 1 --out "$O/threads1"
# The two must agree run for run (everything but wall times).
python3 - "$O" <<'PY'
import json, sys
o = sys.argv[1]
strip = lambda d: {k: v for k, v in d.items() if k not in ("wall_s", "phase_times")}
for s in range(4):
    a = [strip(json.loads(l)) for l in open(f"{o}/threads2/seed-{s}/metrics.jsonl")]
    b = [strip(json.loads(l)) for l in open(f"{o}/threads1/seed-{s}/metrics.jsonl")]
    print(f"seed {s}:", "identical" if a == b else "DIFFERENT")
PY
for i in 1 2 3; do /usr/bin/time -f "default train: %e s" "$ONEDEMO" train --out "$(mktemp -d)/run" > /dev/null; done
