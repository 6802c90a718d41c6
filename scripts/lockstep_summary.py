#!/usr/bin/env python3
"""Issue 24's lockstep diagnostic: summarise and plot the CSVs written by
`cargo run --release -p onedemo-train --example lockstep`.

Usage: scripts/lockstep_summary.py OUT.png LABEL=FILE.csv [LABEL=FILE.csv ...]

FILE.csv.imitation.csv files (written with --imitation-shadow) are summarised
per BC step instead (E's and π's relative divergence), in a table of their own.

For each run: the update of the first jump (the record whose max |Δθ| is more
than 3× the previous one's and above 1e-6: a discrete event such as a tie or
clamp flipping, amplified by Adam), and the divergence at fixed updates. The
plot has the actor's and the critics' relative divergence per update, one curve
per file (needs matplotlib).
"""
import csv
import sys

CHECKPOINTS = [100, 500, 1000, 2000, 5000, 10000, 20000, 40000, 80000]


def load(path):
    """The rows of a CSV (a last line still being written is skipped)."""
    with open(path) as f:
        return [
            {k: float(v) for k, v in row.items()}
            for row in csv.DictReader(f)
            if all(v not in (None, "") for v in row.values())
        ]


def first_jump(rows):
    prev = None
    for r in rows:
        m = r["max_abs"]
        if prev is not None and m > 3 * prev and m > 1e-6:
            return int(r["update"])
        prev = m
    return None


def at(rows, update, key):
    best = min(rows, key=lambda r: abs(r["update"] - update))
    return best[key] if abs(best["update"] - update) <= 20 else float("nan")


IMITATION_STEPS = [1, 10, 50, 100, 200, 500, 1000, 2000]


def imitation_table(runs):
    print("| run (BC step) | " + " | ".join(f"E / π rel. @ {c}" for c in IMITATION_STEPS) + " |")
    print("|---|" + "---:|" * len(IMITATION_STEPS))
    for label, rows in runs:
        by = {int(r["step"]): r for r in rows}
        cells = [
            f"{by[c]['encoder_rel']:.1e} / {by[c]['policy_rel']:.1e}" if c in by else ""
            for c in IMITATION_STEPS
        ]
        print(f"| {label} | " + " | ".join(cells) + " |")
    print()


def main():
    out, specs = sys.argv[1], sys.argv[2:]
    runs, imitation = [], []
    for s in specs:
        label, path = s.split("=", 1)
        (imitation if path.endswith(".imitation.csv") else runs).append((label, load(path)))
    if imitation:
        imitation_table(imitation)
    head = "| run | first jump (update) | " + " | ".join(
        f"actor rel. @ {c}" for c in CHECKPOINTS
    ) + " |"
    print(head)
    print("|---|---:|" + "---:|" * len(CHECKPOINTS))
    for label, rows in runs:
        cells = [f"{at(rows, c, 'actor_rel'):.1e}" for c in CHECKPOINTS]
        print(f"| {label} | {first_jump(rows)} | " + " | ".join(cells) + " |")
    print()
    print("| run | " + " | ".join(f"critic rel. @ {c}" for c in CHECKPOINTS) + " |")
    print("|---|" + "---:|" * len(CHECKPOINTS))
    for label, rows in runs:
        cells = [f"{at(rows, c, 'critic_rel'):.1e}" for c in CHECKPOINTS]
        print(f"| {label} | " + " | ".join(cells) + " |")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("(matplotlib not installed: no plot)", file=sys.stderr)
        return
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for ax, key, title in (
        (axes[0], "actor_rel", "actor ‖θ_p − θ_s‖ / ‖θ_p‖"),
        (axes[1], "critic_rel", "critics ‖θ_p − θ_s‖ / ‖θ_p‖"),
    ):
        for label, rows in runs:
            style = "--" if "control" in label or "tau" in label else "-"
            ax.plot(
                [r["update"] for r in rows],
                [max(r[key], 1e-10) for r in rows],
                style,
                label=label,
                linewidth=1,
            )
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("SAC update")
        ax.set_title(title)
        ax.grid(True, which="major", alpha=0.3)
    axes[0].set_ylabel("relative divergence from the primary")
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}", file=sys.stderr)


if __name__ == "__main__":
    main()
