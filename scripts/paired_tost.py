#!/usr/bin/env python3
"""Issue 24's decision rule: paired comparison of two engines over seeds, and
equivalence by TOST (two one-sided t tests) with margin ±0.05 in normalised
One-Demo score: equivalent when the paired 90% interval of the difference lies
inside (−0.05, +0.05).

Usage:
  scripts/paired_tost.py NAME=SRC [NAME=SRC ...] [--vs REF] [--margin 0.05]

SRC is a comma-separated list of `onedemo experiment` output directories (each
has results.json; per-seed scores are the final evaluation's normalised
One-Demo), or `@seed:score,seed:score,...` for scores recorded in
docs/results.md by an earlier binary; a NAME given twice pools its sources. Every group is compared with REF (the
first group by default) on the seeds both have; and, unpaired (Welch), on all
seeds of each: under training chaos two engines' runs from one seed are not
paired in any deeper sense, so the unpaired interval is the honest one when
the paired differences are no less variable than the scores. Standard library
only.
"""
import json
import math
import sys


def t_cdf(t, df):
    """Student t CDF by Simpson integration of the density (ample for df ≥ 2)."""
    if t < 0:
        return 1.0 - t_cdf(-t, df)
    c = math.exp(math.lgamma((df + 1) / 2) - math.lgamma(df / 2)) / math.sqrt(df * math.pi)
    n = 2000
    h = t / n
    f = lambda x: c * (1 + x * x / df) ** (-(df + 1) / 2)
    s = f(0) + f(t) + sum((4 if k % 2 else 2) * f(k * h) for k in range(1, n))
    return 0.5 + s * h / 3


def t_quantile(p, df):
    lo, hi = 0.0, 50.0
    for _ in range(80):
        mid = (lo + hi) / 2
        if t_cdf(mid, df) < p:
            lo = mid
        else:
            hi = mid
    return (lo + hi) / 2


def load(src):
    scores = {}
    if src.startswith("@"):
        for item in src[1:].split(","):
            seed, score = item.split(":")
            scores[int(seed)] = float(score)
        return scores
    for d in src.split(","):
        with open(f"{d}/results.json") as f:
            r = json.load(f)
        for s in r["seeds"]:
            last = s["records"][-1]
            v = last["one_demo_normalised"]
            scores[int(s["seed"])] = float("nan") if v is None else float(v)
    return scores


def summary(xs):
    n = len(xs)
    m = sum(xs) / n
    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (n - 1)) if n > 1 else float("nan")
    return n, m, sd


def main():
    args = sys.argv[1:]
    margin, ref = 0.05, None
    groups = []
    i = 0
    while i < len(args):
        a = args[i]
        if a == "--margin":
            margin = float(args[i + 1])
            i += 2
            continue
        if a == "--vs":
            ref = args[i + 1]
            i += 2
            continue
        name, src = a.split("=", 1)
        # A name given twice pools its sources (e.g. seeds 0–9 from
        # docs/results.md and seeds 10–19 from a new run directory).
        for n, scores in groups:
            if n == name:
                scores.update(load(src))
                break
        else:
            groups.append((name, load(src)))
        i += 1
    if not groups:
        sys.exit(__doc__)
    ref = ref or groups[0][0]
    base = dict(groups)[ref]
    print("| group | seeds | mean ± 95% CI |")
    print("|---|---:|---:|")
    for name, s in groups:
        n, m, sd = summary(list(s.values()))
        hw = t_quantile(0.975, n - 1) * sd / math.sqrt(n) if n > 1 else float("nan")
        print(f"| {name} | {n} ({min(s)}–{max(s)}) | {m:.3f} ± {hw:.3f} |")
    print()
    print(
        f"| group − {ref} | paired seeds | mean diff | 95% CI | 90% CI | t | "
        f"below {ref} | TOST ±{margin} |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---|")
    for name, s in groups:
        if name == ref:
            continue
        seeds = sorted(set(s) & set(base))
        if len(seeds) < 2:
            print(f"| {name} | {len(seeds)} | (fewer than 2 paired seeds) | | | | | |")
            continue
        d = [s[k] - base[k] for k in seeds]
        n, m, sd = summary(d)
        se = sd / math.sqrt(n)
        q95, q90 = t_quantile(0.975, n - 1), t_quantile(0.95, n - 1)
        lo90, hi90 = m - q90 * se, m + q90 * se
        below = sum(x < 0 for x in d)
        # TOST: p = max of the two one-sided p-values.
        p_lo = 1 - t_cdf((m + margin) / se, n - 1)
        p_hi = t_cdf((m - margin) / se, n - 1)
        verdict = "equivalent" if -margin < lo90 and hi90 < margin else "not shown"
        print(
            f"| {name} | {n} | {m:+.3f} | {m - q95 * se:+.3f} … {m + q95 * se:+.3f} | "
            f"{lo90:+.3f} … {hi90:+.3f} | {m / se:+.2f} | {below} of {n} | "
            f"{verdict} (p = {max(p_lo, p_hi):.3f}) |"
        )

    print()
    print(f"| group − {ref} (unpaired, Welch) | seeds | mean diff | 95% CI | 90% CI | TOST ±{margin} |")
    print("|---|---:|---:|---:|---:|---|")
    nb, mb, sb = summary(list(base.values()))
    for name, s in groups:
        if name == ref:
            continue
        na, ma, sa = summary(list(s.values()))
        va, vb = sa * sa / na, sb * sb / nb
        se = math.sqrt(va + vb)
        df = (va + vb) ** 2 / (va * va / (na - 1) + vb * vb / (nb - 1))
        m = ma - mb
        q95, q90 = t_quantile(0.975, df), t_quantile(0.95, df)
        lo90, hi90 = m - q90 * se, m + q90 * se
        p_lo = 1 - t_cdf((m + margin) / se, df)
        p_hi = t_cdf((m - margin) / se, df)
        verdict = "equivalent" if -margin < lo90 and hi90 < margin else "not shown"
        print(
            f"| {name} | {na} vs {nb} | {m:+.3f} | {m - q95 * se:+.3f} … {m + q95 * se:+.3f} | "
            f"{lo90:+.3f} … {hi90:+.3f} | {verdict} (p = {max(p_lo, p_hi):.3f}) |"
        )


if __name__ == "__main__":
    main()
