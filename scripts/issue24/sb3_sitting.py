"""Issue 24's row "`onedemo rl --env hopper`, default engine, vs SB3 same
sitting": SB3 SAC on Gymnasium's Hopper-v4 at the start and the end, our
binaries alternated between (whole process, `sac.engine = "fused"`, the
default), one thread each, nothing else running.

    /tmp/sb3venv/bin/python scripts/issue24/sb3_sitting.py --binary NAME=PATH [--binary ...] [--steps N] [--rounds R]

Prints env steps/s per run, medians, and each binary's median ÷ SB3's mean.
"""

import argparse
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from compare_sb3 import onedemo_rl, sb3_sac  # noqa: E402  (sets one thread first)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--binary", action="append", required=True, help="NAME=PATH of an onedemo binary built with --features mujoco")
    p.add_argument("--steps", type=int, default=10000)
    p.add_argument("--random-steps", type=int, default=200)
    p.add_argument("--rounds", type=int, default=3)
    a = p.parse_args()
    bins = [b.split("=", 1) for b in a.binary]
    sb3 = [sb3_sac(a.steps, a.random_steps, 0)]
    print(f"SB3 SAC, Hopper-v4, {a.steps} steps: {sb3[0]:.0f} env steps/s", flush=True)
    runs = {name: [] for name, _ in bins}
    for r in range(a.rounds):
        for name, path in bins:
            runs[name].append(onedemo_rl(path, a.steps, a.random_steps, "fused", 0))
            print(f"round {r}: {name}: {runs[name][-1]:.0f} env steps/s", flush=True)
    sb3.append(sb3_sac(a.steps, a.random_steps, 0))
    print(f"SB3 SAC again: {sb3[1]:.0f} env steps/s")
    ref = statistics.mean(sb3)
    for name, xs in runs.items():
        m = statistics.median(xs)
        print(f"{name}: median {m:.0f} env steps/s (runs {', '.join(f'{x:.0f}' for x in xs)}) = {m / ref:.1f}x SB3 (mean {ref:.0f})")


if __name__ == "__main__":
    main()
