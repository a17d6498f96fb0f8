"""Pictures of a closed-loop run (a kido.closed_loop.Log): plots with matplotlib and an animation of the
rendered frames (MP4 through ffmpeg when it is installed, else an animated GIF through Pillow)."""

import shutil

import numpy as np
import pinocchio as pin


def _rpy(q):
    return pin.rpy.matrixToRpy(pin.Quaternion(q[6], q[3], q[4], q[5]).normalized().toRotationMatrix())


def plot_closed_loop(log, path: str, title: str = "kido MPC", control_period: float = 0.0025) -> str:
    """Writes a PNG: base position and orientation against the target, joint torques against their limits,
    contact normal forces, MPC time per update over time and as a histogram. Returns the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 3, figsize=(16, 8.5))
    t, s = log.t, log.summary()
    floating = log.q.shape[1] >= 7 and len(log.feet) > 0
    if floating:
        start = log.q[0, :3]
        for k, name in enumerate("xyz"):
            ax[0, 0].plot(t, 1e3 * (log.q[:, k] - start[k]), color=f"C{k}", label=f"base {name}")
            ax[0, 0].plot(t, 1e3 * (log.target[:, k] - start[k]), "--", color=f"C{k}", lw=0.9)
        ax[0, 0].set(ylabel="base position - start [mm] (dashed: target)")
        rpy = np.degrees([_rpy(q) for q in log.q])
        has_target = np.isfinite(log.target[:, 0]).all()
        rpy_target = np.degrees([_rpy(q) for q in log.target]) if has_target else None
        for k, name in enumerate(("roll", "pitch", "yaw")):
            ax[0, 1].plot(t, rpy[:, k], color=f"C{k}", label=name)
            if rpy_target is not None:
                ax[0, 1].plot(t, rpy_target[:, k], "--", color=f"C{k}", lw=0.9)
        ax[0, 1].set(ylabel="base orientation [deg] (dashed: target)")
    else:
        ax[0, 0].plot(t, log.q)
        ax[0, 0].set(ylabel="q [rad]")
        ax[0, 1].plot(t, log.v)
        ax[0, 1].set(ylabel="v [rad/s]")
    limited = np.isfinite(log.tau_limit) & (log.tau_limit > 0)
    ax[0, 2].plot(t, log.tau[:, limited] / log.tau_limit[limited], lw=0.8)
    ax[0, 2].axhline(1.0, color="k", ls=":", lw=1)
    ax[0, 2].axhline(-1.0, color="k", ls=":", lw=1)
    ax[0, 2].set(ylabel="joint torque / limit", title=f"peak |τ|/limit {s['torque_use_max']:.2f}")
    if len(log.feet):
        for k, foot in enumerate(log.feet):
            ax[1, 0].plot(t, log.contact_force[:, k, 2], label=foot)
        ax[1, 0].set(ylabel="contact normal force [N] (simulator)")
    else:
        ax[1, 0].semilogy(t, log.kkt_error, lw=0.6)
        ax[1, 0].set(ylabel="KKT error at the update's linearisation")
    ax[1, 1].plot(t, log.update_ms, lw=0.6)
    ax[1, 1].axhline(1e3 * control_period, color="r", ls="--", lw=1, label="control period")
    ax[1, 1].set(ylabel="MPC update [ms]", ylim=(0, max(3.0, 1.1 * np.percentile(log.update_ms, 99.5))))
    ax[1, 2].hist(log.update_ms, bins=60, range=(0, max(3.0, np.percentile(log.update_ms, 99.5))))
    for value, style, name in (
        (s["update_ms_median"], "-", "median"),
        (s["update_ms_p99"], "--", "99th pct"),
    ):
        ax[1, 2].axvline(value, color="k", ls=style, lw=1, label=f"{name} {value:.2f} ms")
    ax[1, 2].set(xlabel="MPC update [ms]", ylabel="updates")
    for a in ax.flat:
        a.grid(True, alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=7)
    for a in ax[:, :2].flat:
        a.set_xlabel("t [s]")
    ax[0, 2].set_xlabel("t [s]")
    fig.suptitle(f"{title}: {s['periods']} updates, {s['updates_failed']} failed")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def save_animation(frames, path_without_suffix: str, fps: float) -> str:
    """frames (RGB uint8 images) as path.mp4 (ffmpeg) or path.gif (Pillow); returns the file written."""
    if not frames:
        raise ValueError("no frames to write (render_every=0, or rendering was unavailable)")
    if shutil.which("ffmpeg"):
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.animation as animation
        import matplotlib.pyplot as plt

        height, width = frames[0].shape[:2]
        fig = plt.figure(figsize=(width / 100, height / 100), dpi=100)
        image = fig.figimage(frames[0])
        writer = animation.FFMpegWriter(fps=fps)
        path = path_without_suffix + ".mp4"
        with writer.saving(fig, path, dpi=100):
            for frame in frames:
                image.set_data(frame)
                writer.grab_frame()
        plt.close(fig)
        return path
    from PIL import Image

    path = path_without_suffix + ".gif"
    images = [Image.fromarray(f) for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
    return path
