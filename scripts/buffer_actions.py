#!/usr/bin/env python3
"""How the explorer's actions look next to the demonstrations' (docs/results.md §5).

Usage: scripts/buffer_actions.py DEMO_DIR RUN_DIR [RUN_DIR ...]
Per run, from RUN_DIR/checkpoint/buffer.json (B at the last checkpoint), and for the
demos: mean a² (per action entry), mean (a_k − a_{k−1})² ("jitter", per entry), and the
fraction of entries saturated (|a| > 0.95). A PD expert's actions are smooth; SAC's
sampled actions are not, and the encoder sees (s, a) pairs.
"""
import glob
import json
import statistics
import sys


def stats(trajectories):
    mags, jitter, sat = [], [], []
    for t in trajectories:
        a, d = t["actions"], t["act_dim"]
        # Buffers store flat arrays, demo files one list per step.
        rows = a if a and isinstance(a[0], list) else [a[i:i + d] for i in range(0, len(a), d)]
        mags += [sum(x * x for x in r) / d for r in rows]
        sat += [sum(abs(x) > 0.95 for x in r) / d for r in rows]
        jitter += [sum((rows[i][k] - rows[i - 1][k]) ** 2 for k in range(d)) / d
                   for i in range(1, len(rows))]
    return statistics.mean(mags), statistics.mean(jitter), statistics.mean(sat)


def show(name, trajectories):
    m, j, s = stats(trajectories)
    print(f"{name}: {len(trajectories)} trajectories; mean a² {m:.3f}, jitter {j:.4f}, saturated {s:.3f}")


show(sys.argv[1], [json.load(open(f)) for f in sorted(glob.glob(f"{sys.argv[1]}/*.json"))])
for run in sys.argv[2:]:
    with open(f"{run}/checkpoint/buffer.json") as f:
        show(run, [t for _, t in json.load(f)["items"]])
