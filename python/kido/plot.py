"""Plots of a solve: KKT error per iteration and the joint trajectories (matplotlib, written to a file)."""

import numpy as np


def plot_solve(result, dt: float, path: str, title: str = "kido") -> str:
    """Writes a PNG with log10 KKT error per iteration, q(t), v(t) and u(t); returns the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 7))
    h = result.history
    axes[0, 0].semilogy(h["iteration"], h["kkt_error"], "o-")
    axes[0, 0].set(xlabel="iteration", ylabel="KKT error", title="KKT error per iteration")
    axes[0, 0].grid(True, which="both", alpha=0.3)
    t = dt * np.arange(result.q.shape[0])
    for ax, data, times, name in (
        (axes[0, 1], result.q, t, "q [rad]"),
        (axes[1, 0], result.v, t, "v [rad/s]"),
        (axes[1, 1], result.u, t[:-1], "u [Nm]"),
    ):
        ax.plot(times, data)
        ax.set(xlabel="t [s]", ylabel=name)
        ax.grid(True, alpha=0.3)
    axes[0, 1].legend([f"joint {j + 1}" for j in range(result.q.shape[1])], fontsize=7, ncol=2)
    fig.suptitle(f"{title}: {result.status}, {result.iterations} iterations, cost {result.cost:.6g}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
