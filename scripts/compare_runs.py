#!/usr/bin/env python3
"""Compares two sets of run directories (scripts/identical_outputs_runs.sh):
each file byte-identical, or (metrics, summaries, checkpoint state) identical
except wall time. Checkpoints are compared file by file (networks, optimizers,
buffer, explorer state); `.lock` (a pid) is skipped."""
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
def cbor(b, i=0):
    """(value, next index) of the CBOR item at b[i] (the subset burn's
    records use: ints, strings, arrays, maps)."""
    major, info = b[i] >> 5, b[i] & 31
    i += 1
    if info < 24: n = info
    else:
        w = {24: 1, 25: 2, 26: 4, 27: 8}[info]
        n, i = int.from_bytes(b[i:i + w], 'big'), i + w
    if major == 0: return n, i
    if major == 1: return -1 - n, i
    if major in (2, 3):
        v = b[i:i + n]
        return (v.decode() if major == 3 else bytes(v)), i + n
    if major == 4:
        out = []
        for _ in range(n):
            v, i = cbor(b, i); out.append(v)
        return out, i
    if major == 5:
        out = {}
        for _ in range(n):
            k, i = cbor(b, i); v, i = cbor(b, i); out[k] = v
        return out, i
    raise ValueError(f"CBOR major type {major} at {i}")
def record(b):
    """A burn record's tensors: {name: (dtype, shape, bytes, param_id)}."""
    n = int.from_bytes(b[6:10], 'little')
    header, _ = cbor(b, 10)
    start = (10 + n + 255) // 256 * 256  # the data begin 256-aligned
    data = b[start:]
    return {k: (t['dtype'], tuple(t['shape']), data[t['data_offsets'][0]:t['data_offsets'][1]], t.get('param_id'))
            for k, t in header['tensors'].items()}
MODEL_OF = {'alpha_optim.bpk': 'log_alpha.bpk'}
def tensors(path):
    """The record at path by parameter name, without burn's per-process
    random parameter ids; an optimizer record's entries are renamed from
    their parameter id to the parameter's name in the model record beside it."""
    rec = record(open(path, 'rb').read())
    base = os.path.basename(path)
    if base.endswith('_optim.bpk'):
        model = os.path.join(os.path.dirname(path), MODEL_OF.get(base, base.replace('_optim.bpk', '.bpk')))
        names = {pid: k for k, (_, _, _, pid) in record(open(model, 'rb').read()).items()}
        rec = {names.get(int(k.split('.', 1)[0]), '?') + '.' + k.split('.', 1)[1]: v for k, v in rec.items()}
    return {k: v[:3] for k, v in rec.items()}
def files(root):
    """Every file under root, relative, sorted (checkpoints included)."""
    out = []
    for d, _, names in os.walk(root):
        for n in names:
            out.append(os.path.relpath(os.path.join(d, n), root))
    return sorted(out)
for run in sorted(os.listdir(B)):
    for f in files(os.path.join(B, run)):
        pb, pa = os.path.join(B, run, f), os.path.join(A, run, f)
        if os.path.basename(f) == '.lock': continue
        if not os.path.exists(pa):
            print("MISSING", run, f); bad += 1; continue
        tb, ta = open(pb, 'rb').read(), open(pa, 'rb').read()
        if tb == ta:
            print("identical", run, f); continue
        label = "same except wall time"
        if f.endswith('.bpk'):
            # burn records hold a random id per parameter, drawn per process
            # (two runs of one binary differ in those bytes): compare the
            # tensors by name.
            ok, label = tensors(pb) == tensors(pa), "same tensors (burn record)"
        elif os.path.basename(f) == 'MANIFEST.json':
            mb, ma = json.loads(tb), json.loads(ta)
            # Checksums of the files compared above; the keys must agree.
            ok = mb.keys() == ma.keys()
        elif f.endswith('.json') and not f.endswith('buffer.json'):
            ok = strip(json.loads(tb)) == strip(json.loads(ta))
        elif f.endswith('.jsonl'):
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
        print((label if ok else "DIFFERENT"), run, f)
        bad += not ok
print("differences:", bad)
