"""kido against an independent oracle (issue 11): Ipopt through casadi on a 2-link and a 3-link arm whose
dynamics ipopt_oracle.py writes symbolically. First the oracle itself (its dynamics against pinocchio's, its
solutions against the problem's constraints), then kido against it on a deterministic subset of the random
instances. The full suite: `python tests/python/ipopt_oracle.py --instances 100`."""

import functools

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import ipopt_oracle as oracle
from reference_ocp import TWO_LINK_URDF, TwoLinkProblem

ARM_NAMES = sorted(oracle.ARMS)


@functools.lru_cache(maxsize=None)
def comparison(seed):
    """kido and Ipopt on instance `seed`, computed once per session (several tests read it)."""
    return oracle.compare(oracle.make_instance(seed))


def _state(n, bound):
    return arrays(np.float64, n, elements=st.floats(-bound, bound, allow_nan=False, allow_infinity=False))


# ---------------------------------------------------------------------------------------------------------------
# The oracle's dynamics


@pytest.mark.parametrize("name", ARM_NAMES)
def test_symbolic_rnea_matches_pinocchio(name):
    arm = oracle.ARMS[name]
    model = arm.pinocchio_model()
    data = model.createData()
    assert model.nv == arm.nv and model.gravity.linear.tolist() == list(oracle.GRAVITY)

    @settings(max_examples=300, deadline=None, derandomize=True)
    @given(_state(arm.nv, np.pi), _state(arm.nv, 6.0), _state(arm.nv, 30.0))
    def check(q, v, a):
        np.testing.assert_allclose(
            arm.inverse_dynamics(q, v, a), pin.rnea(model, data, q, v, a), rtol=0, atol=1e-12
        )

    check()


@pytest.mark.parametrize("name", ARM_NAMES)
def test_symbolic_mass_matrix_and_gravity_match_pinocchio(name):
    arm = oracle.ARMS[name]
    model = arm.pinocchio_model()
    data = model.createData()
    rng = np.random.default_rng(7)
    for _ in range(50):
        q = rng.uniform(-np.pi, np.pi, arm.nv)
        M = np.array(pin.crba(model, data, q), copy=True)
        M = np.triu(M) + np.triu(M, 1).T
        np.testing.assert_allclose(arm.mass_matrix(q), M, rtol=0, atol=1e-12)
        np.testing.assert_allclose(
            arm.gravity(q), pin.computeGeneralizedGravity(model, data, q), rtol=0, atol=1e-12
        )


def test_two_link_arm_is_reference_ocps_arm():
    """The same robot as reference_ocp.py's SLSQP reference (its URDF text, written independently)."""
    mine, theirs = oracle.TWO_LINK.pinocchio_model(), pin.buildModelFromXML(TWO_LINK_URDF)
    rng = np.random.default_rng(3)
    for _ in range(20):
        q, v, a = rng.uniform(-3, 3, (3, 2))
        np.testing.assert_allclose(
            pin.rnea(mine, mine.createData(), q, v, a),
            pin.rnea(theirs, theirs.createData(), q, v, a),
            atol=1e-14,
        )


@pytest.mark.parametrize("name", ARM_NAMES)
def test_kido_loads_the_arms_with_the_same_dynamics(name):
    arm = oracle.ARMS[name]
    robot = arm.kido_robot()
    assert robot.nv == arm.nv
    np.testing.assert_array_equal(robot.lower_position_limit, arm.lower_position_limit)
    rng = np.random.default_rng(11)
    for _ in range(10):
        q, v, a = rng.uniform(-2, 2, (3, arm.nv))
        np.testing.assert_allclose(robot.rnea(q, v, a), arm.inverse_dynamics(q, v, a), rtol=0, atol=1e-12)


# ---------------------------------------------------------------------------------------------------------------
# The instances

#: The deterministic subset: every kind, both arms; Ipopt solves the first list and detects infeasibility on the
#: second (infeasible by construction; 210: a reach whose torque box cannot stop the arm in time; 1165: a
#: start_outside whose duals blow up until the Riccati recursion fails, which must lead to the restoration phase).
FEASIBLE_SEEDS = [0, 1, 2, 3, 4, 5, 6, 9, 14, 15, 16, 19, 46, 146]
INFEASIBLE_SEEDS = [7, 8, 17, 18, 210, 1165]


def test_generator_is_deterministic_and_covers_every_kind():
    first, again = oracle.make_instance(42), oracle.make_instance(42)
    assert first.to_json() == again.to_json()
    assert oracle.make_instance(43).to_json() != first.to_json()
    instances = [oracle.make_instance(seed) for seed in range(30)]
    assert {p.kind for p in instances} == set(oracle.KIND_BY_DIGIT.values())
    assert {p.arm for p in instances} == set(oracle.ARMS)
    assert all(10 <= p.N <= 50 and 0.5 <= p.T <= 2.0 for p in instances)
    assert len({p.N for p in instances}) > 10


def test_infeasible_by_construction_instances_are():
    """infeasible_start: q̄ or v̄ outside a box that holds at stage 0. infeasible_hold: every joint boxed near
    q̄, slow, and the raised joint's torque box well below its gravity torque anywhere in the box."""
    for seed in range(7, 100, 10):
        p = oracle.make_instance(seed)
        assert p.kind == "infeasible_start" and p.expected == "infeasible"
        out_q = p.position_bounded(0) and (np.any(p.q0 < p.q_lower) or np.any(p.q0 > p.q_upper))
        out_v = p.velocity_bounded(0) and (np.any(p.v0 < p.v_lower) or np.any(p.v0 > p.v_upper))
        assert out_q or out_v, p.describe()
    for seed in range(8, 100, 10):
        p = oracle.make_instance(seed)
        assert p.kind == "infeasible_hold" and p.expected == "infeasible"
        assert all(p.position_bounded(i) and p.velocity_bounded(i) for i in range(p.N + 1))
        assert np.all(p.q_upper - p.q_lower <= 0.1 + 1e-12) and np.all(p.v_upper <= 0.1)
        rng = np.random.default_rng(seed)
        samples = rng.uniform(p.q_lower, p.q_upper, (200, p.model.nv))
        gravity = np.array([p.model.gravity(q) for q in samples])
        held = [j for j in range(p.model.nv) if np.all(np.abs(gravity[:, j]) >= 1.8 * p.u_upper[j])]
        assert held, p.describe()


def test_feasible_certificates_satisfy_every_constraint():
    """must_fall, swing_up and tight_hold instances marked feasible: their certificate trajectory satisfies
    the dynamics and every box."""
    for seed in range(100):
        p = oracle.make_instance(seed)
        if p.expected != "feasible":
            continue
        certificates = list(oracle._fall_certificates(p)) if p.kind == "must_fall" else [oracle._rest(p)]
        good = [c for c in certificates if oracle.violation(p, *c) == 0.0]
        assert good and oracle.dynamics_residual(p, *good[0]) < 1e-9, seed


# ---------------------------------------------------------------------------------------------------------------
# The oracle's solutions


@pytest.mark.parametrize("seed", FEASIBLE_SEEDS)
def test_ipopt_solution_satisfies_the_dynamics_and_the_limits(seed):
    p, ipopt = comparison(seed).instance, comparison(seed).ipopt
    assert ipopt.status == "Solve_Succeeded", ipopt.status
    assert ipopt.dynamics_residual < 1e-9
    assert ipopt.violation < 1e-7  # Ipopt relaxes bounds by 1e-8 relative (bound_relax_factor)
    assert ipopt.cost == pytest.approx(ipopt.evaluated_cost, rel=1e-12)
    # Forward in time with pinocchio's ABA (independent of the symbolic RNEA): Ipopt's torques give its a.
    model = p.model.pinocchio_model()
    data = model.createData()
    a = np.array([pin.aba(model, data, ipopt.q[i], ipopt.v[i], ipopt.u[i]) for i in range(p.N)])
    np.testing.assert_allclose(a, ipopt.a, rtol=0, atol=1e-7 * max(1.0, np.abs(ipopt.a).max()))


@pytest.mark.parametrize("seed", INFEASIBLE_SEEDS)
def test_ipopt_detects_infeasibility(seed):
    c = comparison(seed)
    assert c.instance.expected in ("infeasible", "unknown")
    assert c.ipopt.status == "Infeasible_Problem_Detected", c.ipopt.status


def _instance_from_reference(r: TwoLinkProblem, bounds=True):
    inf = np.full(2, np.inf)
    return oracle.Instance(
        seed=-1,
        kind="reference",
        arm="two_link",
        T=r.T,
        N=r.N,
        q0=r.q0,
        v0=r.v0,
        q_ref=r.q_ref,
        u_ref=oracle.TWO_LINK.gravity(r.q_ref),
        w_q=r.w_q,
        w_v=r.w_v,
        w_a=r.w_a,
        w_u=r.w_u,
        w_qN=r.w_qN,
        w_vN=r.w_vN,
        u_lower=r.u_lower if bounds else -inf,
        u_upper=r.u_upper if bounds else inf,
        v_lower=r.v_lower if bounds else -inf,
        v_upper=r.v_upper if bounds else inf,
        v_from=0 if bounds else None,
        v_terminal=False,
        q_lower=r.q_lower if bounds else -inf,
        q_upper=r.q_upper if bounds else inf,
        q_from=0 if bounds else None,
        q_terminal=bounds,
    )


def _three_link_reach():
    """A three-link reach from rest hanging down, a torque box only (the weights and N of the first three-link
    instance among seeds 0, 10, 20, ...)."""
    p = oracle.make_instance(
        next(s for s in range(0, 200, 10) if oracle.make_instance(s).arm == "three_link")
    )
    inf = np.full(3, np.inf)
    p.kind, p.q0, p.v0, p.q_ref = "simple", np.zeros(3), np.zeros(3), np.array([0.8, -0.4, 0.6])
    p.u_ref = oracle.THREE_LINK.gravity(p.q_ref)
    p.u_lower, p.u_upper = -8.0 * np.ones(3), 8.0 * np.ones(3)
    p.v_lower, p.v_upper, p.v_from, p.v_terminal = -inf, inf, None, False
    p.q_lower, p.q_upper, p.q_from, p.q_terminal = -inf, inf, None, False
    return p


@pytest.mark.parametrize(
    "make",
    [
        lambda: _instance_from_reference(TwoLinkProblem(), bounds=False),
        lambda: _instance_from_reference(TwoLinkProblem()),
        _three_link_reach,
    ],
    ids=["two_link_unconstrained", "two_link_reference_boxes", "three_link_torque_box"],
)
def test_kido_and_ipopt_agree_on_simple_instances(make):
    p = make()
    c = oracle.compare(p)
    assert c.ipopt.status == "Solve_Succeeded" and c.kido.status == "converged", c.line()
    assert c.cls == "same_optimum", c.line()
    assert abs(c.relative_cost_difference) <= oracle.COST_RTOL
    # the reported cost is the problem's cost of the reported trajectories, for both
    assert c.kido.cost == pytest.approx(c.kido.evaluated_cost, rel=1e-12)
    assert c.kido.dynamics_residual < 1e-9 and c.kido.violation <= 1e-8
    for name in ("q", "v", "a", "u"):
        np.testing.assert_allclose(getattr(c.kido, name), getattr(c.ipopt, name), rtol=0, atol=1e-4)


# ---------------------------------------------------------------------------------------------------------------
# kido against the oracle: the criterion on a deterministic subset

#: kido's failures today, by seed (kido as installed; see the full suite's output for the rest).
KIDO_FAILS_TODAY = {
    46: "must_fall: converges (84 iterations) to a worse local optimum (49.44 vs Ipopt's 42.09)",
    146: "must_fall: converges to a worse KKT point (+2.6 % cost; Ipopt restarted there leaves it for its optimum)",
}


def _criterion_params():
    params = []
    for seed in FEASIBLE_SEEDS + INFEASIBLE_SEEDS:
        marks = []
        if seed in KIDO_FAILS_TODAY:
            marks = [pytest.mark.xfail(strict=True, reason=KIDO_FAILS_TODAY[seed])]
        params.append(pytest.param(seed, marks=marks, id=f"seed{seed}-{oracle.KIND_BY_DIGIT[seed % 10]}"))
    return params


@pytest.mark.parametrize("seed", _criterion_params())
def test_kido_meets_the_ipopt_criterion(seed):
    """Where Ipopt solves: kido converges to the same cost (1e-6 relative) or a lower one, on a trajectory that
    satisfies the dynamics and the boxes. Where Ipopt detects infeasibility: kido reports 'infeasible'."""
    c = comparison(seed)
    assert c.ipopt.status in ("Solve_Succeeded", "Infeasible_Problem_Detected"), c.line()
    if c.ipopt.status == "Solve_Succeeded":
        assert c.kido.status == "converged", c.line()
        assert (
            c.kido.dynamics_residual <= oracle.FEASIBILITY_TOL and c.kido.violation <= oracle.FEASIBILITY_TOL
        )
        assert c.kido.evaluated_cost <= c.ipopt.evaluated_cost * (1 + oracle.COST_RTOL) + 1e-12, c.line()
    else:
        assert c.kido.status == "infeasible", c.line()
    assert oracle.kido_passes(c), c.line()


def test_cli_runs_and_writes_json(tmp_path, capsys):
    out = tmp_path / "suite.json"
    assert oracle.main(["--instances", "2", "--seed", "10", "--quiet", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "2 instances; classes (kido vs Ipopt)" in text and "median" in text
    import json

    data = json.loads(out.read_text())
    assert data["seeds"] == [10, 11] and len(data["instances"]) == 2
    assert sum(data["counts"].values()) == 2
    assert {"class", "ipopt", "kido", "instance"} <= set(data["instances"][0])


def test_cli_selects_a_kind_and_passes_ipopt_options(tmp_path, capsys):
    import json

    out = tmp_path / "suite.json"
    argv = ["--instances", "20", "--kind", "tight_hold", "--quiet", "--no-diagnose", "--json", str(out)]
    assert oracle.main(argv + ["--ipopt-option", "bound_mult_init_method=mu-based"]) == 0
    data = json.loads(out.read_text())
    assert data["seeds"] == [s for s in range(20) if oracle.KIND_BY_DIGIT[s % 10] == "tight_hold"]
    assert data["ipopt_options"]["bound_mult_init_method"] == "mu-based"
    capsys.readouterr()
    with pytest.raises(SystemExit):
        oracle.main(["--ipopt-option", "bound_push"])
    assert "KEY=VALUE" in capsys.readouterr().err


def test_ipopt_variant_comparison_counts_the_criterion(capsys):
    # Ipopt against itself with an option that changes nothing: the same optimum on every instance it solves.
    seeds = [0, 5, 6]
    counts = oracle.compare_ipopt_variant(seeds, {}, {"print_level": 0})
    assert sum(solved for solved, *_ in counts.values()) == len(seeds)
    for solved, meets, worse, better in counts.values():
        assert (meets, worse, better) == (solved, 0, 0)
    capsys.readouterr()
    assert oracle.main(["--instances", "1", "--seed", "6", "--ipopt-variant", "mu_strategy=adaptive"]) == 0
    assert "must_fall         meets" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        oracle.main(["--ipopt-variant", "mu_strategy"])
    assert "--ipopt-variant takes KEY=VALUE" in capsys.readouterr().err
