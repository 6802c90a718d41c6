#!/usr/bin/env python3
"""One row per experiment directory: One-Demo, BC (1 demo) and no encoder, normalised
(mean ± 95% CI over seeds, as `onedemo experiment` wrote them in results.md), seeds,
and the coverage diagnostics. Usage: scripts/summarise_experiments.py DIR [DIR ...]"""
import re
import sys

ROWS = {
    "One-Demo": "one_demo",
    "BC (1 demo)": "bc",
    "no encoder": "no_encoder",
}
DIAG = {
    "demo ending → nearest ending in B": "demo_end",
    "B ending → nearest other ending in B": "buffer_end",
    "demos with an ending in B within 5 %": "covered",
    "demo → nearest buffer trajectory, KL": "demo_kl",
    "buffer → nearest other trajectory, KL": "buffer_kl",
    "imitation loss, own z": "loss_own",
}

print("| experiment | seeds | One-Demo | BC (1 demo) | no encoder | demo→B KL | B→B KL | demo→B ending | demos covered | own-z loss |")
print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
for d in sys.argv[1:]:
    try:
        text = open(f"{d}/results.md").read()
    except OSError:
        continue
    v = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 3 and cells[0] in ROWS:
            v[ROWS[cells[0]]] = cells[2]
        if len(cells) == 2:
            for k, name in DIAG.items():
                if cells[0].startswith(k):
                    v[name] = cells[1].split(" ± ")[0]
    seeds = re.search(r"(\d+) seeds? \(([^)]*)\)", text)
    s = seeds.group(2) if seeds else "?"
    print(
        f"| {d} | {s} | {v.get('one_demo', '?')} | {v.get('bc', '?')} | {v.get('no_encoder', '?')} "
        f"| {v.get('demo_kl', '–')} | {v.get('buffer_kl', '–')} | {v.get('demo_end', '–')} "
        f"| {v.get('covered', '–')} | {v.get('loss_own', '–')} |"
    )
