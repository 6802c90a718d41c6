#!/usr/bin/env python3
"""pmg grid: seeds 2-4 from runs/exp/jobs (binary 9808d9b); seeds 0-1 recovered exactly from
§5.4's 2-seed mean ± t-CI (binary 193f4ec): a, b = m ± h / 12.706."""
import json, statistics, math
T = {2: 12.706, 3: 4.303, 5: 2.776}
S54 = {"knn-kl": (0.030, 1.436), "prefix-kl": (0.044, 3.389), "time-fraction": (0.166, 0.269),
       "new-trajectories": (-0.073, 2.058), "standardise": (0.082, 1.095)}
def ci(v):
    n = len(v); m = statistics.mean(v)
    return m, T[n] * statistics.stdev(v) / math.sqrt(n)
for name, (m, h) in S54.items():
    got = []
    for s in (2, 3, 4):
        try:
            last = open(f"/work/main/runs/exp/jobs/point-multi-goal-{name}-s{s}/seed-{s}/metrics.jsonl").read().strip().splitlines()[-1]
            r = json.loads(last); got.append((r["one_demo_normalised"], r["alpha"], r["diagnostics"].get("demos_covered")))
        except OSError:
            pass
    v = [g[0] for g in got]
    if len(v) < 3:
        print(f"| {name} | only {len(v)} of seeds 2-4 |"); continue
    m3, h3 = ci(v)
    pooled = [m - h / 12.706, m + h / 12.706] + v
    m5, h5 = ci(pooled)
    print(f"| {name} | {m3:.3f} ± {h3:.3f} ({', '.join(f'{x:.3f}' for x in v)}) | {m5:.3f} ± {h5:.3f} | "
          f"α {', '.join(f'{g[1]:.4f}' for g in got)}; covered {', '.join(str(g[2]) for g in got)} |")
