#!/usr/bin/env python3
"""The table of scripts/issue25/best_5seeds.sh: per training seed 100-104, the validation record
chosen (best One-Demo record, and the final one) and the held-out scores of its checkpoint,
normalised; mean ± Student-t 95% interval over the 5 seeds.
    python3 scripts/issue25/best_table.py [runs/issue25/metra]"""
import csv
import re
import statistics
import sys
from pathlib import Path

T95 = {5: 2.776}
M = Path(sys.argv[1] if len(sys.argv) > 1 else "runs/issue25/metra")
RUNS = {100: "L-mean", 101: "L-mean-s101", 102: "L-mean-s102", 103: "L-mean-s103", 104: "L-mean-s104"}
AGENTS = ["One-Demo", "BC (1 demo)", "hindsight π(s, g)", "no encoder"]


def table(path):
    rows, it = {}, None
    for line in path.read_text().splitlines():
        m = re.match(r"\| (.+?) \| \S+ \| (\S+) \|", line)
        if m and m.group(1) in AGENTS:
            rows[m.group(1)] = float(m.group(2))
        m = re.search(r"checkpoint after (\d+) iterations \((\d+) env steps\)", line)
        if m:
            it = (int(m.group(1)), int(m.group(2)))
    return rows, it


def ci(xs):
    return statistics.mean(xs), T95[len(xs)] * statistics.stdev(xs) / len(xs) ** 0.5


for which in ("best", "final"):
    per = {a: [] for a in AGENTS}
    print(f"\n{which} validation record's checkpoint, scored on the held-out demos:")
    print("| seed | iteration (env steps) | validation One-Demo | " + " | ".join(f"held-out {a}" for a in AGENTS) + " |")
    print("|---|---|---|" + "---|" * len(AGENTS))
    for seed, run in RUNS.items():
        recs = list(csv.DictReader(open(M / run / "metrics.csv")))
        held, (it, steps) = table(M / "heldout-5seeds" / f"{which}-{seed}.txt")
        val = next(float(r["one_demo_normalised"]) for r in recs if int(r["iteration"]) == it)
        for a in AGENTS:
            per[a].append(held[a])
        print(f"| {seed} | {it} ({steps}) | {val:.3f} | " + " | ".join(f"{held[a]:.3f}" for a in AGENTS) + " |")
    cells = [f"{ci(per[a])[0]:.3f} ± {ci(per[a])[1]:.3f}" for a in AGENTS]
    print("| mean ± 95% CI | | | " + " | ".join(cells) + " |")
