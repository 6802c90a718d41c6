#!/usr/bin/env python3
"""Issue 25, sixth sitting: for every snapshot of a run (scripts/issue25/snapshots.sh), re-score
it with `onedemo eval` (the run's own demo set, the validation demos) and the explorer ρ's axis
skills (mean action, 5 episodes each), so that One-Demo's score stands beside the score of the
skills π is taught. Incremental: snapshots already in the table are skipped.
Usage: skills_table.py ONEDEMO RUN_DIR OUT_CSV"""
import csv, os, re, subprocess, sys

onedemo, run, out = sys.argv[1:4]
snaps = os.path.join(run + ".snapshots") if not run.endswith(".snapshots") else run
cols = ["iteration", "one_demo_normalised", "no_encoder_normalised", "hindsight_normalised",
        "bc_normalised"]
done, rows = set(), []
if os.path.exists(out):
    rows = list(csv.DictReader(open(out)))
    done = {r["iteration"] for r in rows}
norm = lambda label, text: float(re.search(r"\| " + re.escape(label) + r" \| [-\d.]+ \| (-?[\d.]+|NaN) \|", text).group(1))
for name in sorted(os.listdir(snaps), key=lambda n: int(n.split("-")[1])):
    it = name.split("-")[1]
    if it in done:
        continue
    text = subprocess.run([onedemo, "eval", "--run", os.path.join(snaps, name)], check=True,
                          capture_output=True, text=True).stdout
    row = {"iteration": it, "one_demo_normalised": norm("One-Demo", text),
           "no_encoder_normalised": norm("no encoder", text),
           "hindsight_normalised": norm("hindsight π(s, g)", text),
           "bc_normalised": norm("BC (1 demo)", text)}
    for m in re.finditer(r"z \[(-?[\d.]+)\]: return (-?[\d.]+) \(normalised (-?[\d.]+)\), length ([\d.]+), forward (-?[\d.]+)", text):
        sign = "plus" if float(m.group(1)) > 0 else "minus"
        row[f"skill_{sign}_normalised"] = float(m.group(3))
        row[f"skill_{sign}_length"] = float(m.group(4))
        row[f"skill_{sign}_forward"] = float(m.group(5))
    rows.append(row)
    print(row, flush=True)
keys = cols + ["skill_plus_normalised", "skill_plus_length", "skill_plus_forward",
               "skill_minus_normalised", "skill_minus_length", "skill_minus_forward"]
rows.sort(key=lambda r: int(r["iteration"]))
with open(out + ".tmp", "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=keys)
    w.writeheader()
    w.writerows(rows)
os.replace(out + ".tmp", out)
