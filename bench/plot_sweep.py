"""Plots bench_sweep's JSON like the paper's Fig. 1: ms per iteration per robot (DOF), N and thread count.

Usage: python bench/plot_sweep.py build/bench/bench_sweep.json [--out-prefix PREFIX] [--table]

Writes PREFIX_threads<k>.png for every thread count (one panel per N, grouped bars per robot: one bar per
solver and the dynamics floor; whiskers = interquartile range of the per-solve time per iteration) and
PREFIX_ratios.png (kido / FDDP and kido / floor per cell). PREFIX defaults to the JSON's directory plus
"fig1" (or "fig1_quick" for a quick-mode JSON). --table also prints the Markdown table of BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

SOLVERS = ["kido", "kido-noLS", "FDDP", "DDP", "Intro-invdyn"]
COLORS = {
    "kido": "#d62728",
    "kido-noLS": "#ff9896",
    "FDDP": "#1f77b4",
    "DDP": "#aec7e8",
    "Intro-invdyn": "#2ca02c",
    "floor": "#7f7f7f",
}


def load(path: Path) -> dict:
    with path.open() as f:
        return json.load(f)


def cell_index(data: dict) -> dict[tuple[str, int, int], dict]:
    return {(c["case"], c["N"], c["threads"]): c for c in data["cells"]}


def robots_in_order(data: dict) -> list[tuple[str, int]]:
    return [(c["name"], c["nv"]) for c in data["cases"]]


def solver_entry(cell: dict, name: str) -> dict:
    for s in cell["solvers"]:
        if s["solver"] == name:
            return s
    raise KeyError(name)


def plot_threads(data: dict, threads: int, out: Path) -> None:
    cells = cell_index(data)
    robots = robots_in_order(data)
    horizons = data["settings"]["horizons"]
    series = SOLVERS + ["floor"]
    fig, axes = plt.subplots(1, len(horizons), figsize=(5.5 * len(horizons), 4.2), squeeze=False)
    width = 0.8 / len(series)
    x = np.arange(len(robots))
    for ax, N in zip(axes[0], horizons):
        for k, name in enumerate(series):
            med, lo, hi = [], [], []
            for robot, _ in robots:
                cell = cells.get((robot, N, threads))
                if cell is None:
                    med.append(np.nan)
                    lo.append(0)
                    hi.append(0)
                    continue
                if name == "floor":
                    med.append(cell["floor_ms"])
                    lo.append(0)
                    hi.append(0)
                else:
                    s = solver_entry(cell, name)["iter_ms"]
                    med.append(s["median"])
                    lo.append(s["median"] - s["q1"])
                    hi.append(s["q3"] - s["median"])
            ax.bar(
                x + (k - (len(series) - 1) / 2) * width,
                med,
                width,
                yerr=[lo, hi],
                color=COLORS[name],
                label=name if name != "floor" else "floor N(RNEA+dRNEA)",
                capsize=2,
                error_kw={"elinewidth": 0.8},
            )
        ax.set_xticks(x, [f"{r}\n{nv} DOF" for r, nv in robots])
        ax.set_yscale("log")  # 7 to 32 DOF span two decades
        ax.set_ylabel("ms per iteration (log scale)")
        ax.set_title(f"N = {N}, {threads} thread{'s' if threads > 1 else ''}")
        ax.grid(axis="y", alpha=0.3)
    axes[0][0].legend(fontsize=8)
    load_avg = data["machine"]["load_average_start"]
    fig.suptitle(
        f"Time per iteration (median, whiskers IQR), T = {data['settings']['T']} s; "
        f"{data['machine']['cpu']}, load {load_avg}; kido {data['versions']['kido_source']}",
        fontsize=8,
    )
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def plot_ratios(data: dict, out: Path) -> None:
    cells = data["cells"]
    labels = [f"{c['case']}\nN={c['N']} t={c['threads']}" for c in cells]
    x = np.arange(len(cells))
    fig, ax = plt.subplots(figsize=(max(6, 0.7 * len(cells)), 4))
    ax.bar(x - 0.2, [c["ratios"]["kido_over_fddp"] for c in cells], 0.4, label="kido / FDDP", color="#1f77b4")
    ax.bar(
        x + 0.2, [c["ratios"]["kido_over_floor"] for c in cells], 0.4, label="kido / floor", color="#7f7f7f"
    )
    ax.axhline(0.35, color="#1f77b4", ls="--", lw=0.8, label="goal 0.35x FDDP")
    ax.axhline(1.5, color="#7f7f7f", ls="--", lw=0.8, label="goal 1.5x floor (7 DOF, N=50)")
    ax.set_xticks(x, labels, fontsize=7)
    ax.set_ylabel("ratio of median time per iteration")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def fmt_summary(s: dict) -> str:
    return f"{s['median']:.3f} [{s['q1']:.3f}–{s['q3']:.3f}] ({s['min']:.3f}–{s['max']:.3f})"


def markdown_table(data: dict) -> str:
    """One row per cell: kido's iteration with spread, the other solvers' medians, floor, ratios."""
    lines = [
        "| robot | nv | N | thr | reps | kido iter ms, median [IQR] (min–max) | kido-noLS | FDDP | DDP | Intro "
        "| floor | kido/FDDP | kido/floor | kido iters | kido solve ms | FDDP iters | FDDP solve ms | load |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c in data["cells"]:
        s = {e["solver"]: e for e in c["solvers"]}
        k, f = s["kido"], s["FDDP"]

        def med(name: str) -> str:
            return f"{s[name]['iter_ms']['median']:.3f}"

        def its(e: dict) -> str:
            return f"{min(e['iterations'])}–{max(e['iterations'])}"

        lines.append(
            f"| {c['case']} | {c['nv']} | {c['N']} | {c['threads']} | {c['repeats']} | {fmt_summary(k['iter_ms'])} "
            f"| {med('kido-noLS')} | {med('FDDP')} | {med('DDP')} | {med('Intro-invdyn')} | {c['floor_ms']:.3f} "
            f"| **{c['ratios']['kido_over_fddp']:.2f}×** | **{c['ratios']['kido_over_floor']:.2f}×** | {its(k)} "
            f"| {k['solve_ms']['median']:.1f} | {its(f)} | {f['solve_ms']['median']:.1f} "
            f"| {c['load_average_start'].split()[0]} |"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("json", type=Path)
    parser.add_argument("--out-prefix", type=str, default=None)
    parser.add_argument("--table", action="store_true", help="print the Markdown table too")
    args = parser.parse_args()
    data = load(args.json)
    if args.out_prefix is None:
        stem = "fig1_quick" if data.get("mode") == "quick" else "fig1"
        prefix = str(args.json.parent / stem)
    else:
        prefix = args.out_prefix
    written = []
    for threads in data["settings"]["threads"]:
        out = Path(f"{prefix}_threads{threads}.png")
        plot_threads(data, threads, out)
        written.append(out)
    out = Path(f"{prefix}_ratios.png")
    plot_ratios(data, out)
    written.append(out)
    print("plots written: " + ", ".join(str(p) for p in written))
    if args.table:
        print(markdown_table(data))


if __name__ == "__main__":
    main()
