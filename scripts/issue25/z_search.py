#!/usr/bin/env python3
"""Issue 25, sixth sitting — an oracle diagnosis, not a method: does π(s, z) contain a hopping
behaviour for *any* z? For a run checkpoint, N contexts z are drawn (half around 0, half around
the validation demo's z = E(demo_000), with random scales up to 1.5× the demo z's per-entry size),
each run for one hopper episode (reset seed 7000) and scored by hopper's return — the reward picks
the z, which One-Demo never may. If the best z returns far more than z_demo, E maps the demo to the
wrong place; if no z hops, π itself lacks the behaviour (the data and labels do).
Usage: z_search.py RUN_DIR [N=150] [--best]   (needs the onedemo package, `maturin develop`)"""
import glob
import sys

import numpy as np
import onedemo

args = [a for a in sys.argv[1:] if a != "--best"]
run = onedemo.Run.load(args[0], best="--best" in sys.argv)
n = int(args[1]) if len(args) > 1 else 150
env = onedemo.make("hopper")
demo = onedemo.load_demo(sorted(glob.glob("assets/demos/validation/hopper/demo_*.json"))[0])
z_demo, _ = run.encode(demo["observations"], demo["actions"])


def episode(z, seed=7000):
    obs, _ = env.reset(seed=seed)
    total = 0.0
    for t in range(1000):
        obs, r, terminated, truncated, _ = env.step(run.act(obs, z))
        total += r
        if terminated or truncated:
            return total, t + 1
    return total, 1000


rng = np.random.default_rng(1)
scale = np.linalg.norm(z_demo) / np.sqrt(z_demo.size)
found = []
for i in range(n):
    z = rng.standard_normal(z_demo.shape) * rng.uniform(0, 1.5) * scale + (z_demo if i % 2 else 0)
    z = z.astype(np.float32)
    r, steps = episode(z)
    found.append((r, steps, float(np.linalg.norm(z - z_demo))))
found.sort(reverse=True)
r_demo, l_demo = episode(z_demo.astype(np.float32))
print(f"{args[0]} (iteration {run.iterations}): z_demo return {r_demo:.0f} ({l_demo} steps); "
      f"best of {n} z: {found[0][0]:.0f} ({found[0][1]} steps, ‖z − z_demo‖ {found[0][2]:.2f}); "
      f"median {found[n // 2][0]:.0f}; z returning > 1650: {sum(r > 1650 for r, _, _ in found)}/{n}")
