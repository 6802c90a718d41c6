#!/usr/bin/env python3
"""Compares two sets of run directories (scripts/identical_outputs_runs.sh):
each file byte-identical, or (metrics, summaries) identical except wall time."""
import json, sys, os, csv, io
B, A = sys.argv[1], sys.argv[2]
bad = 0
TIME = {"wall_s", "t_collect", "t_imitate", "t_relabel", "t_explore", "phase_times"}
def num(v):
    """A CSV cell as a number where it is one (so 1e-7 == 0.0000001), NaN equal to NaN."""
    try:
        f = float(v)
        return "nan" if f != f else f
    except (TypeError, ValueError):
        return v
def strip(o):
    if isinstance(o, dict):
        return {k: strip(v) for k, v in o.items() if k not in TIME}
    if isinstance(o, list):
        return [strip(v) for v in o]
    return o
for run in sorted(os.listdir(B)):
    for f in sorted(os.listdir(os.path.join(B, run))):
        pb, pa = os.path.join(B, run, f), os.path.join(A, run, f)
        if os.path.isdir(pb): continue
        if not os.path.exists(pa):
            print("MISSING", run, f); bad += 1; continue
        tb, ta = open(pb, 'rb').read(), open(pa, 'rb').read()
        if tb == ta:
            print("identical", run, f); continue
        if f.endswith('.jsonl'):
            lb = [strip(json.loads(l)) for l in tb.decode().splitlines() if l.strip()]
            la = [strip(json.loads(l)) for l in ta.decode().splitlines() if l.strip()]
            ok = lb == la
        elif f.endswith('.csv'):
            rb = list(csv.DictReader(io.StringIO(tb.decode()))); ra = list(csv.DictReader(io.StringIO(ta.decode())))
            cells = lambda rows: [{k: num(v) for k, v in strip(r).items()} for r in rows]
            ok = cells(rb) == cells(ra) and tb.decode().splitlines()[0] == ta.decode().splitlines()[0]
        elif f == 'summary.md':
            ok = tb.decode().splitlines()[1:] == ta.decode().splitlines()[1:]
        else:
            ok = False
        print(("same except wall time" if ok else "DIFFERENT"), run, f)
        bad += not ok
print("differences:", bad)
