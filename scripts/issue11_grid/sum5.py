#!/usr/bin/env python3
"""One markdown row per merged 5-seed dir: One-Demo (mean ± CI, per seed), BC, no encoder,
hindsight, demos covered, alpha (from results.md and each seed's last metrics.jsonl record)."""
import json, sys, os
for d in sys.argv[1:]:
    label = os.path.basename(d)
    try:
        text = open(f"{d}/results.md").read()
    except OSError:
        print(f"| {label} | missing |"); continue
    row = {}
    for line in text.splitlines():
        c = [x.strip() for x in line.strip().strip("|").split("|")]
        if len(c) == 3 and c[0] in ("One-Demo", "BC (1 demo)", "no encoder", "hindsight π(s, g)"):
            row[c[0]] = c[2]
        if len(c) == 2 and c[0].startswith("demos with an ending in B"):
            row["covered"] = c[1]
        if len(c) == 2 and c[0].startswith("SAC temperature"):
            row["alpha"] = c[1]
    per = []
    for s in range(5):
        try:
            last = open(f"{d}/seed-{s}/metrics.jsonl").read().strip().splitlines()[-1]
            per.append(f"{json.loads(last)['one_demo_normalised']:.3f}")
        except OSError:
            per.append("–")
    print(f"| {label} | {row.get('One-Demo','?')} ({', '.join(per)}) | {row.get('BC (1 demo)','?')} | "
          f"{row.get('no encoder','?')} | {row.get('hindsight π(s, g)','?')} | {row.get('covered','?')} | {row.get('alpha','?')} |")
