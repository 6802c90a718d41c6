"""Env steps per second from Python (issue 27's benchmark; docs/benchmarks.md).

    python crates/onedemo-py/benches/steps.py [--steps N] [--repeats R]

Rows: the Rust loop (`_onedemo.rust_step_seconds`, the baseline), one env from
Python (`env.step` in a Python loop, the same actions as the Rust loop), the
difference per step = Python's overhead; `make_vec(id, 16)` against Gymnasium's
`SyncVectorEnv` of 16 of our envs; Gymnasium's own Hopper-v4 (PyPI `mujoco`)
beside ours when both are installed. Median of R repeats, one process, one thread.
"""

import argparse
import statistics
import time

import gymnasium
import numpy as np

import onedemo
from onedemo import _onedemo


def pattern(steps, act_dim):
    """The actions `rust_step_seconds` takes: the same episodes, the same
    number of resets, in both loops."""
    t = np.arange(steps)[:, None]
    k = np.arange(act_dim)[None, :]
    return ((((t * 7 + k * 13) % 21) - 10) / 10.0).astype(np.float32)


def python_loop(env, steps, rng):
    actions = pattern(steps, env.action_space.shape[0])
    env.reset(seed=0)
    start = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    return (time.perf_counter() - start) / steps


def vector_loop(vec, steps, rng):
    actions = rng.uniform(-1, 1, size=(steps, *vec.action_space.shape)).astype(np.float32)
    vec.reset(seed=0)
    start = time.perf_counter()
    for a in actions:
        vec.step(a)
    return (time.perf_counter() - start) / (steps * vec.num_envs)


def median(f, repeats):
    return statistics.median(f() for _ in range(repeats))


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--steps", type=int, default=20000)
    p.add_argument("--repeats", type=int, default=5)
    args = p.parse_args()
    rng = np.random.default_rng(0)
    rows = []
    ids = [i for i in ("point-multi-goal", "hopper") if i in onedemo.env_ids()]
    for env_id in ids:
        env = onedemo.make(env_id)
        # Interleaved, so drift in the machine's speed hits both alike; the
        # overhead is the median of the paired differences.
        pairs = [
            (_onedemo.rust_step_seconds(env_id, args.steps), python_loop(env, args.steps, rng))
            for _ in range(args.repeats)
        ]
        rust = statistics.median(r for r, _ in pairs)
        py = statistics.median(p for _, p in pairs)
        diffs = sorted(p - r for r, p in pairs)
        rows.append((f"{env_id}: Rust loop", rust))
        rows.append((f"{env_id}: onedemo.make, Python loop", py))
        rows.append((f"{env_id}: Python's overhead per step (paired median; range {diffs[0] * 1e6:.2f} to {diffs[-1] * 1e6:.2f} µs)", statistics.median(diffs)))
    n = 16
    vec = onedemo.make_vec("point-multi-goal", n)
    sync = gymnasium.vector.SyncVectorEnv([lambda: onedemo.make("point-multi-goal") for _ in range(n)])
    rows.append((f"point-multi-goal: make_vec({n}), per env step", median(lambda: vector_loop(vec, args.steps // n, rng), args.repeats)))
    rows.append((f"point-multi-goal: SyncVectorEnv({n}), per env step", median(lambda: vector_loop(sync, args.steps // n, rng), args.repeats)))
    try:
        theirs = gymnasium.make("Hopper-v4")
        rows.append(("Gymnasium Hopper-v4 (PyPI mujoco), Python loop", median(lambda: python_loop(theirs, args.steps, rng), args.repeats)))
    except Exception as e:  # gymnasium[mujoco] not installed
        print(f"(Gymnasium's Hopper-v4 unavailable: {e})")
    print(f"| measure | µs/step | steps/s |\n|---|---:|---:|")
    for name, s in rows:
        rate = f"{1 / s:,.0f}" if s > 0 else "—"
        print(f"| {name} | {s * 1e6:.2f} | {rate} |")


if __name__ == "__main__":
    main()
