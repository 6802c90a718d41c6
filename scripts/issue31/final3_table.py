#!/usr/bin/env python3
"""Per-seed table of scripts/issue31/final3.sh's runs: the evaluation demos (each seed's final
record in metrics.csv) and the held-out set (heldout-seed-K.txt), normalised.
    python3 scripts/issue31/final3_table.py [runs/issue31/final3]"""
import csv
import re
import statistics
import sys
from pathlib import Path

T95 = {5: 2.776}  # Student t, 4 degrees of freedom


def ci(xs):
    m = statistics.mean(xs)
    return m, T95[len(xs)] * statistics.stdev(xs) / len(xs) ** 0.5


def heldout(path):
    rows = {}
    for line in path.read_text().splitlines():
        m = re.match(r"\| (One-Demo|BC \(1 demo\)|hindsight π\(s, g\)|no encoder) \| \S+ \| (\S+) \|", line)
        if m:
            rows[m.group(1)] = float(m.group(2))
    return rows


root = Path(sys.argv[1] if len(sys.argv) > 1 else "runs/issue31/final3")
cols = [("One-Demo", "one_demo_normalised"), ("BC (1 demo)", None),
        ("hindsight π(s, g)", "hindsight_normalised"), ("no encoder", "no_encoder_normalised")]
for v in sorted(root.glob("sawyer-reach-*")):
    for demos in ("evaluation", "held-out"):
        per = {c: [] for c, _ in cols}
        for k in range(5):
            if demos == "evaluation":
                last = list(csv.DictReader(open(v / f"seed-{k}" / "metrics.csv")))[-1]
                refs = heldout(v / f"seed-{k}" / "summary.md") if (v / f"seed-{k}" / "summary.md").exists() else {}
                for c, key in cols:
                    per[c].append(float(last[key]) if key else refs.get(c, float("nan")))
            else:
                h = heldout(v / f"heldout-seed-{k}.txt")
                for c, _ in cols:
                    per[c].append(h[c])
        cells = []
        for c, _ in cols:
            m, h = ci(per[c])
            cells.append(f"{c} {m:.3f} ± {h:.3f} ({', '.join(f'{x:.3f}' for x in per[c])})")
        print(f"{v.name}, {demos}: " + "; ".join(cells))
