"""Why Python's overhead per step is larger on hopper than on point-multi-goal
(docs/benchmarks.md, issue 27): the same Python code runs slower when something
between steps has evicted the caches, as MuJoCo's hopper step does.

    python scripts/issue27/cache.py [--steps N] [--repeats R]

point-multi-goal's Python loop with a numpy buffer of K KiB touched before each
step: the loop's time outside the Rust env (RawEnv.env_seconds), less the time
of touching the buffer alone, against K. Thread CPU time; medians of R repeats.
"""

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import onedemo

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "crates/onedemo-py/benches"))
from steps import pattern  # noqa: E402


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--steps", type=int, default=5000)
    p.add_argument("--repeats", type=int, default=10)
    args = p.parse_args()
    env = onedemo.make("point-multi-goal")
    raw = env._raw
    actions = pattern(args.steps, env.action_space.shape[0])
    print("| buffer touched before each step | Python's time outside the env (µs/step) | the env's step (µs) |")
    print("|---:|---:|---:|")
    for kib in (0, 64, 256, 1024):
        buf = np.ones(max(1, kib * 1024 // 8))
        outside, inside = [], []
        for _ in range(args.repeats):
            env.reset(seed=0)
            e0 = raw.env_seconds()
            t = time.thread_time()
            for a in actions:
                if kib:
                    buf += 1.0
                _, _, te, tr, _ = env.step(a)
                if te or tr:
                    env.reset()
            total = time.thread_time() - t
            env_time = raw.env_seconds() - e0
            t = time.thread_time()
            if kib:
                for _ in actions:
                    buf += 1.0
            touch = time.thread_time() - t
            outside.append((total - env_time - touch) / args.steps)
            inside.append(env_time / args.steps)
        print(f"| {kib} KiB | {statistics.median(outside) * 1e6:.2f} | {statistics.median(inside) * 1e6:.2f} |")


if __name__ == "__main__":
    main()
