#!/usr/bin/env python3
"""Issue 31: the last record of each run under runs/issue31/ENV (or the dirs given),
with BC (1 demo) normalised from the run's own references.

    python3 scripts/issue31/summary.py sawyer-reach [--curve]
"""
import csv, json, os, sys

def norm(x, r, e):
    return (x - r) / (e - r) if e != r else float("nan")

def rows(d):
    with open(os.path.join(d, "metrics.csv")) as f:
        return list(csv.DictReader(f))

def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    curve = "--curve" in sys.argv
    dirs = []
    for a in args:
        base = os.path.join("runs/issue31", a)
        if os.path.isdir(os.path.join(a, "checkpoint")) or os.path.isfile(os.path.join(a, "metrics.csv")):
            dirs.append(a)
        elif os.path.isdir(base):
            dirs += sorted(os.path.join(base, x) for x in os.listdir(base))
    print(f"{'run':44} {'steps':>6} {'1demo':>7} {'noenc':>7} {'hinds':>7} {'BC':>7} {'cover':>5} {'own':>5} {'box':>5} {'boxmiss':>7}")
    for d in dirs:
        try:
            rs = rows(d)
            ref = json.load(open(os.path.join(d, "references.json")))
        except (OSError, ValueError):
            continue
        if not rs:
            continue
        r0, e0 = ref["random"]["mean"], ref["expert"]["mean"]
        bc = norm(ref["bc"]["mean"], r0, e0)
        for r in (rs if curve else rs[-1:]):
            f = lambda k: float(r.get(k, "nan") or "nan")
            print(f"{os.path.basename(d)[:44]:44} {r['env_steps']:>6} {f('one_demo_normalised'):7.3f} {f('no_encoder_normalised'):7.3f} "
                  f"{f('hindsight_normalised'):7.3f} {bc:7.3f} {f('demos_covered'):5.2f} {f('goal_own_reached'):5.2f} "
                  f"{f('goal_box_reached'):5.2f} {f('goal_box_miss'):7.3f}")

if __name__ == "__main__":
    main()
