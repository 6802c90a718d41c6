"""Stable-Baselines3's SAC on onedemo's point-multi-goal, from Gymnasium's
registry (an example: torch and SB3 are not dependencies of onedemo or its CI).

    pip install ./crates/onedemo-py stable-baselines3
    python crates/onedemo-py/examples/sb3_sac.py --steps 20000

The reward is the env's own (−distance to the task's goal at the last step,
docs/environments.md); the task (which goal) is drawn at each reset and hidden
from the observation, so SAC learns a compromise — the point of One-Demo is
that a demonstration says which goal is meant.
"""

import argparse

import gymnasium
from stable_baselines3 import SAC

import onedemo  # registers onedemo/* with Gymnasium


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--steps", type=int, default=20000)
    args = p.parse_args()
    env = gymnasium.make(onedemo.gym_id("point-multi-goal"))
    model = SAC("MlpPolicy", env, verbose=1, seed=0)
    model.learn(total_timesteps=args.steps)
    obs, info = env.reset(seed=123)
    total = 0.0
    while True:
        action, _ = model.predict(obs, deterministic=True)
        obs, reward, terminated, truncated, info = env.step(action)
        total += reward
        if terminated or truncated:
            break
    print(f"task {info['task']}: final reward {reward:.3f}")


if __name__ == "__main__":
    main()
