#!/usr/bin/env python3
"""Issue 25: B's trajectories grouped by the METRA skill they were collected with (a run's
checkpoint: buffer.json and metra.json): per group, how many, their mean length and their mean
and largest forward distance x_T = sum_k v_k * dt (hopper: velocity entry 5, dt 0.008 s, as
onedemo_train::locomotion computes it). 1-D skills are grouped by sign, 2-D ones by direction
in eighths of a turn (angle / pi, rounded to 0.25).

usage: skill_split.py RUN_DIR
"""
import json
import math
import statistics as st
import sys

VELOCITY, DT = 5, 0.008

run = sys.argv[1]
buffer = json.load(open(f"{run}/checkpoint/buffer.json"))
skills = json.load(open(f"{run}/checkpoint/metra.json"))["skills"]
groups = {}
for tid, t in buffer["items"]:
    o, d = t["observations"], t["obs_dim"]
    n = len(o) // d - 1
    dist = sum(o[(k + 1) * d + VELOCITY] for k in range(n)) * DT
    z = skills[str(tid)]
    key = f"z = {z[0]:+.0f}" if len(z) == 1 else \
        f"angle/pi = {round(math.atan2(z[1], z[0]) / math.pi * 4) / 4:+.2f}"
    groups.setdefault(key, []).append((n, dist))
for key, g in sorted(groups.items()):
    print(f"{key}: {len(g)} trajectories, length mean {st.mean(x[0] for x in g):.0f}, "
          f"forward distance mean {st.mean(x[1] for x in g):.2f} m max {max(x[1] for x in g):.2f} m")
