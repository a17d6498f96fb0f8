"""The README's demo runs, converges and writes its plot."""

import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TARGETS = ("forward", "back", "left", "right", "lowered", "pitched")  # examples/anymal_posture.py


def test_demo_runs_and_writes_its_plot(tmp_path):
    out = tmp_path / "demo.png"
    proc = subprocess.run(
        [sys.executable, os.path.join(ROOT, "examples", "arm_reaching.py"), "--seed", "0", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "status: converged" in proc.stdout
    assert out.stat().st_size > 10_000


def test_demo_with_limits_converges_inside_them(tmp_path):
    out = tmp_path / "limits.png"
    proc = subprocess.run(
        [sys.executable, os.path.join(ROOT, "examples", "arm_reaching.py"), "--limits", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "interior point:" in proc.stdout and "status: converged" in proc.stdout
    assert "max violation: 0.00e+00" in proc.stdout


def test_anymal_posture_example_converges_and_writes_its_pictures(tmp_path):
    """The paper's Fig. 3 example: six posture targets converge; the plots and the MuJoCo picture exist."""
    prefix = tmp_path / "anymal"
    proc = subprocess.run(
        [sys.executable, os.path.join(ROOT, "examples", "anymal_posture.py"), "--out", str(prefix)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    summary = [line for line in proc.stdout.splitlines() if line.split()[:1] and line.split()[0] in TARGETS]
    assert len(summary) == 6 and all(line.split()[1] == "converged" for line in summary), proc.stdout
    assert (tmp_path / "anymal_trajectories.png").stat().st_size > 10_000
    if "render skipped" not in proc.stdout:  # no OpenGL backend: the example says so and goes on
        assert (tmp_path / "anymal_final.png").stat().st_size > 5_000


def run_example(script, *args, timeout=600):
    """examples/<script> with the given arguments; its exit status 0 asserted, its stdout returned."""
    command = [sys.executable, os.path.join(ROOT, "examples", script), *map(str, args)]
    proc = subprocess.run(command, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout


def test_anymal_mpc_example_stays_within_its_bounds(tmp_path):
    """The issue-12 scenario, shortened: 2 s of posture targets, then the 80 N push (2.5 s); the example
    itself exits 1 if the robot falls, slips, lifts a foot or exceeds a limit."""
    out = run_example("anymal_mpc.py", "--duration", 2, "--no-video", "--out", tmp_path)
    assert "posture: 2.0 s simulated" in out and "push: 2.5 s simulated" in out
    assert (tmp_path / "posture.png").stat().st_size > 10_000 and (tmp_path / "summary.json").exists()


def test_arm_mpc_example_tracks_its_target(tmp_path):
    out = run_example("arm_mpc.py", "--duration", 2.5, "--no-video", "--out", tmp_path)
    assert "hand tracking error after 1 s" in out
    assert (tmp_path / "tracking.png").stat().st_size > 10_000
