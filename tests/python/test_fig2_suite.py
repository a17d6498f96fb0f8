"""The paper's Fig. 2 set-up on the iiwa and the Panda with random torque, velocity and position limits (issue 11):
the instance generator and its classification by construction (fig2_suite.py), then kido on a deterministic
subset that covers every kind on both robots. The full suite: `python tests/python/fig2_suite.py --instances 200`.
"""

import functools
import json

import numpy as np
import pytest

import fig2_suite as suite

#: kido's failures of the property today, by seed: xfail(strict). In the full suite (seeds 0-999) there are none
#: since the restoration phase starts at Ipopt's barrier max(mu, |c|_inf) and the line search is a filter.
KIDO_FAILS_TODAY = {}


#: The subset kido runs on: seeds 0-15 are every kind on both robots (robot = seed % 2, kind = seed // 2 % 8;
#: 8, an iiwa weak_torque instance of the unknown class, is left to the full suite: kido reports it infeasible
#: after 4 s); 22/23 add starts outside both the position and the velocity boxes, 24/57 weak_torque
#: instances a rollout certifies (iiwa, Panda), 32 an unknown-class iiwa reach, and KIDO_FAILS_TODAY. About 25 s
#: on two cores.
SUBSET = [s for s in range(16) if s != 8] + [22, 23, 24, 32, 57] + sorted(KIDO_FAILS_TODAY)


@functools.lru_cache(maxsize=None)
def instance(seed):
    return suite.make_instance(seed)


@functools.lru_cache(maxsize=None)
def run(seed):
    """kido on instance `seed`, once per session."""
    return suite.run_instance(instance(seed))


# ---------------------------------------------------------------------------------------------------------------
# The robots and the generator


def test_builtin_iiwa_has_the_data_sheet_limits_and_kido_loads_it():
    robot = suite.load_robot("iiwa")
    assert robot.nv == 7 and not robot.has_floating_base
    deg = np.radians([170, 120, 170, 120, 170, 120, 175])
    np.testing.assert_allclose(robot.upper_position_limit, deg)
    np.testing.assert_allclose(robot.lower_position_limit, -deg)
    np.testing.assert_allclose(robot.upper_effort_limit, [320, 320, 176, 176, 110, 40, 40])
    np.testing.assert_allclose(robot.upper_velocity_limit, np.radians([85, 85, 100, 75, 130, 135, 135]))
    # upright at q = 0: no gravity torque; the shoulder horizontal carries the whole arm
    np.testing.assert_allclose(robot.gravity_torque(np.zeros(7)), 0, atol=1e-12)
    q = np.zeros(7)
    q[1] = np.pi / 2
    mass = sum(row[5] for row in suite.IIWA14_JOINTS[1:])
    assert abs(robot.gravity_torque(q)[1]) > 9.81 * mass * 0.2


def test_generator_is_deterministic_and_covers_every_kind_on_both_robots():
    assert instance(5).to_json() == suite.make_instance(5).to_json()
    assert suite.make_instance(21).to_json() != instance(5).to_json()
    seen = {(instance(s).kind, instance(s).robot) for s in range(16)}
    assert seen == {(k, r) for k in suite.KINDS for r in suite.ROBOTS}
    for s in range(16):
        p = instance(s)
        assert p.T == 1.0 and p.N == 50 and p.q0.shape == p.v0.shape == (7,)
        assert p.expected in suite.CLASSES
    assert {instance(s).expected for s in SUBSET} == set(suite.CLASSES)


def test_infeasible_by_construction_instances_are():
    """infeasible_start: the start violates a box that holds at stage 0 (fixed by (3)). infeasible_hold: every
    stage boxed near q̄, slow, and hold_argument's inequality holds with a margin."""
    for seed in range(12, 200, 16):
        p = suite.make_instance(seed)
        assert p.kind == "infeasible_start" and p.expected == "infeasible", p.describe()
        out_q = p.position_bounded(0) and (np.any(p.q0 < p.q_lower) or np.any(p.q0 > p.q_upper))
        out_v = p.velocity_bounded(0) and (np.any(p.v0 < p.v_lower) or np.any(p.v0 > p.v_upper))
        assert out_q or out_v, p.describe()
    for seed in (14, 15, 30, 31):
        p = instance(seed)
        assert p.kind == "infeasible_hold" and p.expected == "infeasible", p.proof
        assert all(p.position_bounded(i) and p.velocity_bounded(i) for i in range(p.N + 1))
        proved, text = suite.hold_argument(p, suite.load_robot(p.robot), safety=4.0)
        assert proved, text


def test_certificates_satisfy_the_dynamics_and_every_bound_with_a_margin():
    """Each certified-feasible instance of the subset: the first certificate that certificates() yields and
    that holds is a dynamically exact trajectory strictly inside every box."""
    for seed in SUBSET:
        p = instance(seed)
        if p.expected != "feasible":
            continue
        robot = suite.load_robot(p.robot)
        name = p.proof.split(" (")[0]
        trajectory = next(t for n, t in suite.certificates(p, robot) if n == name)
        check = suite.check_trajectory(p, robot, *trajectory)
        assert check["dynamics"] <= 1e-9 and check["min_slack"] >= suite.CERTIFICATE_MARGIN, (seed, check)


def test_start_outside_instances_start_outside_their_boxes():
    for seed in (6, 7, 22, 23):
        p = instance(seed)
        assert p.kind == "start_outside" and 0 < min(k for k in (p.q_from, p.v_from) if k is not None)
        (q_lo, q_hi), (v_lo, v_hi), _ = p.stage_bounds()
        k = min(k for k in (p.q_from, p.v_from) if k is not None)
        outside = (
            np.any(p.q0 < q_lo[k])
            or np.any(p.q0 > q_hi[k])
            or np.any(p.v0 < v_lo[k])
            or np.any(p.v0 > v_hi[k])
        )
        assert outside, p.describe()


def test_discretisation_is_kidos():
    """check_trajectory's Euler steps and RNEA are kido's: a converged solution's residual is round-off."""
    r = run(4)  # moving: v̄ != 0, every box
    assert r.status == "converged" and r.check["dynamics"] <= 1e-8, r.line()


# ---------------------------------------------------------------------------------------------------------------
# kido on the subset


def _params():
    params = []
    for seed in SUBSET:
        marks = (
            [pytest.mark.xfail(strict=True, reason=KIDO_FAILS_TODAY[seed])]
            if seed in KIDO_FAILS_TODAY
            else []
        )
        p = instance(seed)
        params.append(pytest.param(seed, marks=marks, id=f"seed{seed}-{p.robot}-{p.kind}-{p.expected}"))
    return params


@pytest.mark.parametrize("seed", _params())
def test_kido_meets_the_property(seed):
    """Certified feasible: converged, on a trajectory that satisfies the dynamics and every bound to 1e-6.
    Infeasible by construction: status 'infeasible'. Any converged result: finite and within its limits."""
    r = run(seed)
    p = r.instance
    assert not r.failures, f"{r.line()}\n{r.failures}\n{r.reason}\n{p.describe()}"
    if p.expected == "feasible":
        assert r.status == "converged"
    if p.expected == "infeasible":
        assert r.status == "infeasible"
    if r.status == "converged":
        assert r.check["finite"] and r.check["violation"] <= suite.FEASIBILITY_TOL
        assert r.check["dynamics"] <= suite.FEASIBILITY_TOL


def test_summary_counts_every_run(capsys):
    runs = [run(seed) for seed in SUBSET]
    table = suite.summarise(runs)
    text = capsys.readouterr().out
    assert f"{len(runs)} instances" in text and "median it" in text
    assert sum(sum(table[c]["all"].values()) for c in suite.CLASSES) == len(runs)
    for cls in suite.CLASSES:
        assert table[cls]["all"] == {
            o: table[cls]["iiwa"][o] + table[cls]["panda"][o] for o in suite.OUTCOMES
        }


def test_cli_runs_and_writes_json(tmp_path, capsys):
    out = tmp_path / "fig2.json"
    assert suite.main(["--instances", "2", "--seed", "12", "--quiet", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "2 instances (class by construction" in text and "the property holds on 2/2" in text
    data = json.loads(out.read_text())
    assert data["seeds"] == [12, 13] and len(data["instances"]) == 2
    assert data["counts"]["infeasible"]["all"]["infeasible"] == 2
    assert {"instance", "status", "outcome", "passes", "check"} <= set(data["instances"][0])
