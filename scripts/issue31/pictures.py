#!/usr/bin/env python3
"""Issue 31's pictures (docs/results/issue31/):

    python3 scripts/issue31/pictures.py competence OUT.png RUN_DIR...   # goal-reaching curves
    python3 scripts/issue31/pictures.py proposals OUT.png RUN_DIR DEMO_DIR  # goals and endings

competence: per run, the fraction of the goal explorer's own episodes (since the previous
record) and of the box-goal evaluation episodes that end within 5 % of the goal box's diagonal,
against env steps (metrics.csv's goal_own_reached, goal_box_reached), and demos_covered.
proposals: the goals the explorer pursued and the endings it reached (the checkpoint's explorer
state), coloured by episode, projected to x-y and x-z, with the demos' endings (red crosses).
"""
import csv, glob, json, os, sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt


def competence(out, runs):
    fig, axes = plt.subplots(1, 3, figsize=(15, 4), sharey=True)
    for run in runs:
        rows = list(csv.DictReader(open(os.path.join(run, "metrics.csv"))))
        x = [int(r["env_steps"]) for r in rows]
        label = os.path.basename(run.rstrip("/"))
        for ax, key in zip(axes, ["goal_own_reached", "goal_box_reached", "demos_covered"]):
            ax.plot(x, [float(r[key] or "nan") for r in rows], marker="o", label=label)
    for ax, title in zip(axes, ["own episodes reached (≤ 5 % D)", "box goals reached (≤ 5 % D)",
                                "demo endings covered by B"]):
        ax.set_title(title)
        ax.set_xlabel("env steps")
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


def proposals(out, run, demo_dir):
    state = json.load(open(os.path.join(run, "checkpoint", "state.json")))
    c = state["conditioned_explorer"]
    ids = sorted(int(k) for k in c["goals"])
    goals = [c["goals"][str(i)] for i in ids]
    ends = [c["endings"][str(i)] for i in ids]
    demos = []
    for f in sorted(glob.glob(os.path.join(demo_dir, "demo_*.json"))):
        d = json.load(open(f))
        obs = d["observations"]
        last = obs[-1] if isinstance(obs[0], list) else obs[-d["obs_dim"]:]
        demos.append(last[:3])
    fig, axes = plt.subplots(2, 2, figsize=(10, 9))
    for col, (a, b, name) in enumerate([(0, 1, "x-y"), (0, 2, "x-z")]):
        for row, (pts, what) in enumerate([(goals, "goals pursued"), (ends, "endings reached")]):
            ax = axes[row][col]
            sc = ax.scatter([p[a] for p in pts], [p[b] for p in pts], c=ids, s=8, cmap="viridis")
            ax.scatter([p[a] for p in demos], [p[b] for p in demos], marker="x", c="red", s=40,
                       label="demo endings")
            ax.set_title(f"{what} ({name})")
            ax.set_xlabel("xyz"[a]); ax.set_ylabel("xyz"[b])
    axes[0][0].legend(fontsize=7)
    fig.colorbar(sc, ax=axes, label="episode")
    fig.suptitle(os.path.basename(run.rstrip("/")))
    fig.savefig(out, dpi=100)


if __name__ == "__main__":
    kind, out = sys.argv[1], sys.argv[2]
    os.makedirs(os.path.dirname(out) or ".", exist_ok=True)
    if kind == "competence":
        competence(out, sys.argv[3:])
    else:
        proposals(out, sys.argv[3], sys.argv[4])
