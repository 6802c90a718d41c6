#!/usr/bin/env python3
"""Issue 25: how far B's trajectories (a run checkpoint's buffer.json) or a demo set's
demonstrations move forward, from hopper's observed forward velocity (entry 5, dt 0.008 s):
x_T = sum_k v_k * dt, as onedemo_train::locomotion computes it.

usage: buffer_locomotion.py RUN/checkpoint/buffer.json | DEMO_DIR ...
"""
import glob
import json
import statistics as st
import sys

VELOCITY, HEIGHT, DT = 5, 0, 0.008


def rows(t):
    o, d = t["observations"], t["obs_dim"]
    if o and isinstance(o[0], list):  # demo files store one list per step
        o = [y for r in o for y in r]
    return [o[k * d:(k + 1) * d] for k in range(len(o) // d)]


def stats(t):
    s = rows(t)[1:]
    n = len(s)
    v = [r[VELOCITY] for r in s]
    return n, sum(v) * DT, (sum(v) / n if n else 0.0)


for path in sys.argv[1:]:
    if path.endswith(".json"):
        items = [t for _, t in json.load(open(path))["items"]]
    else:
        items = [json.load(open(f)) for f in sorted(glob.glob(path + "/demo_*.json"))]
    s = [stats(t) for t in items]
    n, x, v = zip(*s)
    print(
        f"{path}: {len(s)} trajectories, length mean {st.mean(n):.0f}, "
        f"full length (1000) {sum(1 for k in n if k >= 1000)}, "
        f"forward distance mean {st.mean(x):.2f} m max {max(x):.2f} m, "
        f"mean velocity mean {st.mean(v):.2f} sd {st.pstdev(v):.2f} max {max(v):.2f} m/s"
    )
