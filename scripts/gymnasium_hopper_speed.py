"""Gymnasium's Hopper-v4 env steps per second, random actions with resets,
as the reference for docs/benchmarks.md (the same loop as the `hopper` case
of `cargo bench -p onedemo-envs --features mujoco --bench mujoco_step`).

Setup (a venv; PyPI's `mujoco` wheel bundles its own MuJoCo, 2.3.7 here,
where onedemo links Debian's 2.2.2):
    python3 -m venv /tmp/gymvenv
    /tmp/gymvenv/bin/pip install gymnasium==0.29.1 mujoco==2.3.7 imageio
    /tmp/gymvenv/bin/python scripts/gymnasium_hopper_speed.py
Prints the median of 5 repeats of 20 000 steps.
"""

import statistics
import time

import gymnasium as gym
import numpy as np


def run(env, rng, steps):
    env.reset(seed=0)
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(rng.uniform(-1.0, 1.0, 3).astype(np.float32))
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - t0)


def main():
    env = gym.make("Hopper-v4")
    rng = np.random.default_rng(0)
    run(env, rng, 2000)  # warm-up
    rates = [run(env, rng, 20000) for _ in range(5)]
    print(f"Gymnasium Hopper-v4: median {statistics.median(rates):.0f} steps/s "
          f"(runs: {', '.join(f'{r:.0f}' for r in rates)})")


if __name__ == "__main__":
    main()
