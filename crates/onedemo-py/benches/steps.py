"""Env steps per second from Python (issue 27's benchmark; docs/benchmarks.md).

    python crates/onedemo-py/benches/steps.py [--steps N] [--repeats R]

Rows: the Rust loop (`_onedemo.rust_step_seconds`, the baseline), one env from
Python (`env.step` in a Python loop, the same actions as the Rust loop), and
Python's overhead per step two ways: the paired difference of the two loops,
and the Python loop's time outside the Rust env's step and reset
(`RawEnv.env_seconds`, a clock inside the binding; it leaves out the env's own
run-to-run variation); `make_vec(id, 16)` against Gymnasium's `SyncVectorEnv` of 16 of
our envs (and for hopper, `make_vec` on one thread and in parallel, on the wall clock); Gymnasium's own Hopper-v4 (PyPI `mujoco`) beside ours when both are
installed. Times are this thread's CPU time (`time.thread_time`: the VM's
steal time is not in it); medians and interquartile ranges of R interleaved
repeats, one process, one thread.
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
    start = time.thread_time()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    return (time.thread_time() - start) / steps


def python_loop_outside(env, steps):
    """(seconds per step, of which outside the Rust env), for our env."""
    raw = env.unwrapped._raw
    inside = raw.env_seconds()
    per_step = python_loop(env, steps, None)
    return per_step, per_step - (raw.env_seconds() - inside) / steps


def rust_loop(env_id, steps):
    start = time.thread_time()
    _onedemo.rust_step_seconds(env_id, steps)
    return (time.thread_time() - start) / steps


def vector_loop(vec, steps, rng, clock=time.thread_time):
    actions = rng.uniform(-1, 1, size=(steps, *vec.action_space.shape)).astype(np.float32)
    vec.reset(seed=0)
    start = clock()
    for a in actions:
        vec.step(a)
    return (clock() - start) / (steps * vec.num_envs)


def vector_wall(vec, steps, rng):
    """The wall clock: parallel copies run on other threads than this one."""
    return vector_loop(vec, steps, rng, clock=time.perf_counter)


def repeat(f, repeats):
    return [f() for _ in range(repeats)]


def quartiles(xs):
    q = statistics.quantiles(xs, n=4) if len(xs) > 1 else [xs[0]] * 3
    return q[0], statistics.median(xs), q[2]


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
        # Interleaved, so drift in the machine's speed hits both alike.
        rust, py, outside = [], [], []
        for _ in range(args.repeats):
            rust.append(rust_loop(env_id, args.steps))
            p, o = python_loop_outside(env, args.steps)
            py.append(p)
            # Against a Rust loop whose own time outside the env (a loop, the
            # actions' arithmetic) is a few ns per step.
            outside.append(o)
        diffs = [p - r for r, p in zip(rust, py)]
        rows.append((f"{env_id}: Rust loop", rust))
        rows.append((f"{env_id}: onedemo.make, Python loop", py))
        rows.append((f"{env_id}: Python's overhead per step, paired loop difference", diffs))
        rows.append((f"{env_id}: Python's overhead per step, time outside the Rust env", outside))
    n = 16
    vec = onedemo.make_vec("point-multi-goal", n)
    sync = gymnasium.vector.SyncVectorEnv([lambda: onedemo.make("point-multi-goal") for _ in range(n)])
    rows.append((f"point-multi-goal: make_vec({n}), per env step", repeat(lambda: vector_loop(vec, args.steps // n, rng), args.repeats)))
    rows.append((f"point-multi-goal: SyncVectorEnv({n}), per env step", repeat(lambda: vector_loop(sync, args.steps // n, rng), args.repeats)))
    if "hopper" in ids:
        # Wall time here, not thread time: the parallel copies run on other threads.
        for label, parallel in (("on one thread", False), ("parallel=None (auto)", None)):
            try:
                v = onedemo.make_vec("hopper", n, parallel=parallel)
            except TypeError:  # a build from before the option: its make_vec is one thread
                v = onedemo.make_vec("hopper", n)
                label += " (this build: one thread)"
            rows.append((f"hopper: make_vec({n}) {label}, per env step, wall", repeat(lambda: vector_wall(v, args.steps // n, rng), args.repeats)))
        hs = gymnasium.vector.SyncVectorEnv([lambda: onedemo.make("hopper") for _ in range(n)])
        rows.append((f"hopper: SyncVectorEnv({n}), per env step, wall", repeat(lambda: vector_wall(hs, args.steps // n, rng), args.repeats)))
    try:
        theirs = gymnasium.make("Hopper-v4")
        rows.append(("Gymnasium Hopper-v4 (PyPI mujoco), Python loop", repeat(lambda: python_loop(theirs, args.steps, rng), args.repeats)))
    except Exception as e:  # gymnasium[mujoco] not installed
        print(f"(Gymnasium's Hopper-v4 unavailable: {e})")
    print("| measure | µs/step, median | interquartile range | steps/s |\n|---|---:|---:|---:|")
    for name, xs in rows:
        lo, mid, hi = quartiles(xs)
        rate = f"{1 / mid:,.0f}" if mid > 0 else "—"
        print(f"| {name} | {mid * 1e6:.2f} | {lo * 1e6:.2f} – {hi * 1e6:.2f} | {rate} |")


if __name__ == "__main__":
    main()
