"""Record a demonstration from Python, save it in onedemo's format, and
imitate it with a One-Demo run trained by the CLI.

    onedemo train --out runs/pmg               # ~1 min on this 2-core machine
    pip install ./crates/onedemo-py
    python crates/onedemo-py/examples/record_and_imitate.py runs/pmg

The "expert" here is a hand-written PD controller toward goal 2 — any Python
policy would do; what One-Demo needs is one trajectory of the task.
"""

import sys

import numpy as np

import onedemo


def pd_to(goal, obs):
    pos, vel = obs[0:2], obs[2:4]
    return np.clip((25.0 * (goal - pos) - 10.0 * vel) / 10.0, -1, 1).astype(np.float32)


def main(run_dir):
    env = onedemo.make("point-multi-goal", render_mode="rgb_array")
    obs, info = env.reset(seed=4242, options={"task": 2})
    goal = obs[4 + 2 * 2: 6 + 2 * 2]
    observations, actions, rewards = [obs], [], []
    while True:
        a = pd_to(goal, obs)
        obs, r, terminated, truncated, info = env.step(a)
        observations.append(obs)
        actions.append(a)
        rewards.append(r)
        if terminated or truncated:
            break
    demo = {
        "meta": {
            "env_id": "point-multi-goal",
            "env_version": env.env_spec["version"],
            "backend": env.env_spec["backend"],
            "mujoco_version": None,
            "expert": "python-pd",
            "seed": 4242,
            "metric": env.env_spec["metric"],
            "score": float(rewards[-1]),
            "created_by": "crates/onedemo-py/examples/record_and_imitate.py",
        },
        "observations": np.stack(observations),
        "actions": np.stack(actions),
        "rewards": np.asarray(rewards, dtype=np.float32),
        "terminated": terminated,
        "truncated": truncated,
        "task": info["task"],
    }
    onedemo.save_demo(demo, "my_demo.json")
    print(f"recorded: final distance {-rewards[-1]:.3f} to goal 2; saved my_demo.json")
    run = onedemo.Run.load(run_dir)
    scores = run.imitate("my_demo.json", episodes=5, seed=0)
    print(f"One-Demo imitating it from 5 other starts: {np.round(scores, 3)}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "runs/point-multi-goal-seed0")
