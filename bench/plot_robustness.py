"""Plots bench_robustness's JSON like the paper's Fig. 2: log10 of each solver's optimality measure per
iteration, one panel per solver, every trial a line (coloured by outcome), the convergence threshold dashed.

kido's panels show its KKT error (l2 norm of the KKT residual); crocoddyl's show its own stopping value
(|d_0 + d_1/2|, the expected cost decrease of a full step, compared with th_stop). The two are different
quantities (the paper makes the same caveat): compare shapes and outcomes, not levels.

Usage: .venv/bin/python bench/plot_robustness.py [JSON] [--out DIR] [--each]
  JSON defaults to build/bench/bench_robustness.json; writes DIR/robustness_fig2.png (all panels) and, with
  --each, DIR/robustness_<solver>.png (one per solver); DIR defaults to bench/figures.
"""

import argparse
import json
import math
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
COLOURS = {"converged": "tab:blue", "stalled": "tab:orange", "diverged": "tab:red"}
FLOOR = 1e-16  # measures of exactly 0 are drawn here (log10 undefined)


def log10_series(values):
    """log10 of the measures; None (non-finite in the JSON) ends the line."""
    out = []
    for v in values:
        if v is None or not math.isfinite(v):
            break
        out.append(math.log10(max(abs(v), FLOOR)))
    return out


def counts(solver):
    return f"{solver['converged']} converged, {solver['diverged']} diverged, {solver['stalled']} stalled"


def draw_panel(ax, solver):
    # Converged trials first, so failures are drawn on top.
    order = {"converged": 0, "stalled": 1, "diverged": 2}
    for trial in sorted(solver["trials"], key=lambda t: order.get(t["outcome"], 3)):
        ys = log10_series(trial["history"]["measure"])
        colour = COLOURS.get(trial["outcome"], "black")
        alpha = 0.35 if trial["outcome"] == "converged" else 0.8
        ax.plot(range(len(ys)), ys, color=colour, linewidth=0.7, alpha=alpha)
        if trial["outcome"] != "converged" and ys:  # where it ended (a diverged run may have one point)
            ax.plot(len(ys) - 1, ys[-1], marker="x", color=colour, markersize=5)
    ax.axhline(math.log10(solver["tolerance"]), color="black", linestyle="--", linewidth=0.8)
    measure = "KKT error" if solver["name"].startswith("kido") else "crocoddyl stop"
    ax.set_title(f"{solver['name']}\n{counts(solver)}", fontsize=9)
    ax.set_xlabel("iteration")
    ax.set_ylabel(f"log10 {measure}")
    ax.grid(True, linewidth=0.3)


def slug(name):
    return re.sub(r"[^a-z0-9]+", "_", name.lower()).strip("_")


def caption(data):
    return (
        f"{data['trials']} trials (seeds {data['seed']} + t), 7-DOF Panda, T = 1 s, N = 50, "
        f"max {data['max_iterations']} iterations; blue converged, orange stalled, red diverged; "
        "dashed: convergence threshold"
    )


def plot_all(data, out_dir):
    solvers = data["solvers"]
    fig, axes = plt.subplots(1, len(solvers), figsize=(4.2 * len(solvers), 4.2), squeeze=False)
    for ax, solver in zip(axes[0], solvers):
        draw_panel(ax, solver)
    fig.suptitle(caption(data), fontsize=9)
    fig.tight_layout()
    path = out_dir / "robustness_fig2.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return [path]


def plot_each(data, out_dir):
    paths = []
    for solver in data["solvers"]:
        fig, ax = plt.subplots(figsize=(5, 4))
        draw_panel(ax, solver)
        fig.tight_layout()
        path = out_dir / f"robustness_{slug(solver['name'])}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


def main():
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "json", nargs="?", default=ROOT / "build" / "bench" / "bench_robustness.json", type=Path
    )
    parser.add_argument("--out", default=ROOT / "bench" / "figures", type=Path)
    parser.add_argument("--each", action="store_true", help="also one PNG per solver")
    args = parser.parse_args()
    data = json.loads(args.json.read_text())
    args.out.mkdir(parents=True, exist_ok=True)
    paths = plot_all(data, args.out) + (plot_each(data, args.out) if args.each else [])
    for path in paths:
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
