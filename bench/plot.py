"""Plots a JSON of bench/ and prints its tables (bench/run.sh calls it after every run).

Usage: python bench/plot.py JSON [--out-prefix PREFIX] [--table]. Sweep and legged: PREFIX_threads<k>.png, bars
of the time per iteration per robot, N, solver and the floor (whiskers IQR); --table: BENCHMARKS.md's table (and
the sweep's goals).
Robustness: PREFIX.png, log10 of each trial's optimality measure per iteration, a panel per solver (kido: KKT
error; crocoddyl: its stop value |d_0 + d_1/2|: compare shapes, not levels). Constrained (--table): the
per-state table. PREFIX: next to the JSON, fig1, legged or robustness_fig2 (+ _quick).
"""

import argparse
import json
import math
from itertools import takewhile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COLOURS = {"kido": "#d62728", "kido-noLS": "#ff9896", "FDDP": "#1f77b4", "DDP": "#aec7e8"}
COLOURS |= {"Intro-invdyn": "#2ca02c", "floor": "#7f7f7f"}
OUTCOMES = {"converged": "tab:blue", "stalled": "tab:orange", "diverged": "tab:red"}


def solver(cell, name):
    return next(s for s in cell["solvers"] if s["solver"] == name)


def col(s, key):  # one figure of every solve (state) of a solver
    return [r[key] for r in s["solves"]]


def it_ms(cell, name):
    return cell["floor_ms"] if name == "floor" else solver(cell, name)["iter_ms"]["median"]


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return "\n".join(lines + ["| " + " | ".join(str(x) for x in row) + " |" for row in rows])


def save(fig, out):
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    print(f"plot written: {out}")


def sweep_bars(data, threads, out):
    cells = {(c["case"], c["N"], c["threads"]): c for c in data["cells"]}
    robots, horizons = [(c["name"], c["nv"]) for c in data["cases"]], data["settings"]["horizons"]
    fig, axes = plt.subplots(1, len(horizons), figsize=(5.5 * len(horizons), 4.2), squeeze=False)
    x, width = np.arange(len(robots)), 0.8 / len(COLOURS)
    for ax, N in zip(axes[0], horizons):
        for k, (name, colour) in enumerate(COLOURS.items()):
            found = [cells.get((robot, N, threads)) for robot, _ in robots]
            med = [it_ms(c, name) if c else np.nan for c in found]
            spread = [solver(c, name)["iter_ms"] if c and name != "floor" else None for c in found]
            iqr = [(m - s["q1"], s["q3"] - m) if s else (0, 0) for m, s in zip(med, spread)]
            label, offset = (
                "floor N(RNEA+dRNEA)" if name == "floor" else name,
                (k - (len(COLOURS) - 1) / 2) * width,
            )
            ax.bar(x + offset, med, width, yerr=np.transpose(iqr), label=label, color=colour, capsize=2)
        ax.set_xticks(x, [f"{r}\n{nv} DOF" for r, nv in robots])
        ax.set(yscale="log", ylabel="ms per iteration (log scale)", title=f"N = {N}, {threads} thread(s)")
        ax.grid(axis="y", alpha=0.3)
    axes[0][0].legend(fontsize=8)
    m, source = data["machine"], data["versions"]["kido_source"]
    title = f"Time per iteration (median, whiskers IQR), T = {data['settings']['T']} s; {m['cpu']}"
    fig.suptitle(f"{title}, load {m['load_average_start']}; kido {source}", fontsize=8)
    save(fig, out)


def cell_table(data):  # the sweep's and ANYmal's, a column per solver; the sweep's goals
    names = [s["solver"] for s in data["cells"][0]["solvers"]]
    against = [n for n in names if not n.startswith("kido")] + ["floor"]
    header = "robot|nv|N|thr|reps|kido iter ms, median [IQR] (min–max); iters; solve ms".split("|")
    header += [f"{n} iter ms; iters; solve ms" for n in names[1:]] + ["floor"]
    header += [f"kido/{n}" for n in against] + ["load"]
    rows = []
    for c in data["cells"]:
        kido = "{median:.3f} [{q1:.3f}–{q3:.3f}] ({min:.3f}–{max:.3f})".format(**c["solvers"][0]["iter_ms"])
        times = [kido] + [f"{it_ms(c, n):.3f}" for n in names[1:]]
        for k, s in enumerate(c["solvers"]):  # iterations: min–max over the states
            its = col(s, "iterations")
            times[k] += f"; {min(its)}–{max(its)}; {s['solve_ms']['median']:.1f}"
        ratios = [f"**{it_ms(c, 'kido') / it_ms(c, n):.2f}×**" for n in against]
        head = [c["case"], c["nv"], c["N"], c["threads"], c["repeats"]]
        rows.append(head + times + [f"{c['floor_ms']:.3f}"] + ratios + [c["load_average_start"].split()[0]])
    goals = "\n\n" + sweep_goals(data) if data["benchmark"].startswith("sweep") else ""
    return table(header, rows) + goals


def sweep_goals(data):
    """The speed goals of issue 3 on the medians of the time per iteration (reported, never asserted)."""
    one = {(c["case"], c["N"]): c for c in data["cells"] if c["threads"] == 1}
    seven = [c for c in one.values() if c["nv"] == 7 and c["N"] == 50]
    two = [c for c in data["cells"] if c["threads"] == 2 and c["N"] == 100 and (c["case"], 100) in one]
    goals = [  # (goal, bound, its cells, what kido's time in a cell is divided by)
        ("kido <= 0.35x FDDP per iteration, 1 thread", 0.35, one.values(), lambda c: it_ms(c, "FDDP")),
        ("kido <= 1.5x the floor, 7 DOF, N = 50, 1 thread", 1.5, seven, lambda c: it_ms(c, "floor")),
        ("kido on 2 threads faster than on 1, N = 100", 1, two, lambda c: it_ms(one[c["case"], 100], "kido")),
    ]
    lines = []
    for goal, bound, cells, reference in goals:
        values = [it_ms(c, "kido") / reference(c) for c in cells]
        text = ", ".join(f"{c['case']} N={c['N']} {v:.2f}" for c, v in zip(cells, values))
        lines.append(f"{'MET' if all(v <= bound for v in values) else 'NOT'} {goal}: {text}")
    return "\n".join(lines)


def robustness_plot(data, out):
    solvers = data["cells"][0]["solvers"]
    fig, axes = plt.subplots(1, len(solvers), figsize=(4.2 * len(solvers), 4.2), squeeze=False)
    for ax, s in zip(axes[0], solvers):
        outcomes = col(s, "outcome")
        rank = [list(OUTCOMES).index(o) for o in outcomes]
        for t in sorted(range(len(outcomes)), key=rank.__getitem__):  # failures on top
            history = s["solves"][t]["history"]["measure"]
            measures = takewhile(lambda v: v is not None, history)  # null: non-finite
            ys, colour = [math.log10(max(abs(v), 1e-16)) for v in measures], OUTCOMES[outcomes[t]]
            failed = outcomes[t] != "converged"
            ax.plot(range(len(ys)), ys, color=colour, linewidth=0.7, alpha=0.8 if failed else 0.35)
            if failed and ys:  # where it ended
                ax.plot(len(ys) - 1, ys[-1], marker="x", color=colour, markersize=5)
        ax.axhline(math.log10(s["tolerance"]), color="black", linestyle="--", linewidth=0.8)
        ax.set_title(s["solver"] + "\n" + ", ".join(f"{outcomes.count(o)} {o}" for o in OUTCOMES), fontsize=9)
        ax.set(xlabel="iteration", ylabel="log10 " + ("KKT error" if s["solver"][:4] == "kido" else "stop"))
        ax.grid(True, linewidth=0.3)
    caption = f"{data['trials']} trials (seeds {data['seed']} + t), 7-DOF Panda, T = 1 s, N = 50, max "
    caption += f"{data['max_iterations']} iterations; blue converged, orange stalled, red diverged; dashed: "
    fig.suptitle(caption + "convergence threshold", fontsize=9)
    save(fig, out)


def constrained_table(data):
    rows = data["cells"][0]["solvers"]
    by = {s["solver"]: s["solves"] for s in rows}
    lines = []
    for i, (torque, box) in enumerate(zip(by["kido, torque limits"], by["crocoddyl BoxFDDP, torque box"])):
        runs = [r["solves"][i] for r in rows]
        row = [f"{r['iterations']}{'' if r['converged'] else ' (not conv.)'} / {r['cost']:.4f}" for r in runs]
        excess = by["kido, no limits (reference)"][i]["extra"]["violation_torque"]
        gap = f"{100 * (box['cost'] / torque['cost'] - 1):+.2f}%"
        lines.append([i, *row, gap, f"{excess:.2f}", f"{box['extra']['violation_velocity']:.3f}"])
    extra = "BoxFDDP cost vs kido torque|unconstrained torque excess (N m)|BoxFDDP velocity viol. (rad/s)"
    return "per state: iterations / final cost\n\n" + table(["state", *by, *extra.split("|")], lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("json", type=Path)
    parser.add_argument("--out-prefix")
    parser.add_argument("--table", action="store_true", help="print the tables of BENCHMARKS.md too")
    args = parser.parse_args()
    data = json.loads(args.json.read_text())
    kind = data["benchmark"].split("_")[0]
    stem = {"sweep": "fig1", "robustness": "robustness_fig2"}.get(kind, kind)
    prefix = args.out_prefix or str(args.json.parent / (stem + ("_quick" if data["mode"] == "quick" else "")))
    if kind in ("sweep", "legged"):
        for threads in data["settings"]["threads"]:
            sweep_bars(data, threads, f"{prefix}_threads{threads}.png")
    if kind == "robustness":
        robustness_plot(data, f"{prefix}.png")
    tables = {"sweep": cell_table, "constrained": constrained_table, "legged": cell_table}
    if args.table and kind in tables:
        print(tables[kind](data))


if __name__ == "__main__":
    main()
