#!/usr/bin/env python3
"""Where the exploration buffer's trajectories end, for point-multi-goal runs.

Usage: scripts/buffer_endpoints.py RUN_DIR [RUN_DIR ...]
Reads RUN_DIR/checkpoint/buffer.json (the replay buffer B at the last
checkpoint) and prints, per run: how many trajectories end within 0.1 m /
0.3 m of a goal, the mean |x|, |y| of their final positions, and the
quadrants they end in. The demos (assets/demos/point-multi-goal) end at a
goal (±0.5, ±0.5) and stop.
"""
import collections
import json
import math
import statistics
import sys

for run in sys.argv[1:]:
    with open(f"{run}/checkpoint/buffer.json") as f:
        items = json.load(f)["items"]
    near = collections.Counter()
    ends, quadrants = [], collections.Counter()
    for _, t in items:
        d = t["obs_dim"]
        last = t["observations"][-d:]
        x, y = last[0], last[1]
        goals = [(last[4 + 2 * k], last[5 + 2 * k]) for k in range(4)]
        dist = min(math.hypot(x - gx, y - gy) for gx, gy in goals)
        near["within 0.1 m"] += dist < 0.1
        near["within 0.3 m"] += dist < 0.3
        ends.append((abs(x), abs(y)))
        quadrants[("+" if x > 0 else "-") + ("+" if y > 0 else "-")] += 1
    print(
        f"{run}: {len(items)} trajectories; {near['within 0.1 m']} end within 0.1 m of a goal, "
        f"{near['within 0.3 m']} within 0.3 m; mean |x| {statistics.mean(e[0] for e in ends):.2f}, "
        f"mean |y| {statistics.mean(e[1] for e in ends):.2f}; quadrants {dict(sorted(quadrants.items()))}"
    )
