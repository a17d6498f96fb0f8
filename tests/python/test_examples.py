"""The README's demo runs, converges and writes its plot."""

import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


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
