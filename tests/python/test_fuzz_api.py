"""kido's Python API fuzzed with hypothesis (issue 11): random shapes (wrong lengths, 0-d, 2-d), dtypes (float32,
integers, bool, complex, object), memory layouts (non-contiguous slices, Fortran order), values (NaN, ±inf, 1e-300,
1e300, negative weights, zero), option values of every kind and type, random constraint combinations (infeasible
bounds included), horizons, stage indices and initial guesses of every size, on the 2-link arm of reference_ocp.py
(and the Panda for contacts, which the 2-link arm cannot hold without a singular stage).

The contract (README, "Bad input raises ValueError ..."):
  * every call succeeds or raises ValueError/TypeError with a message that says what to fix (nanobind raises
    TypeError for arguments of the wrong type); a valid argument in any layout or real dtype is accepted;
  * no crash, no hang;
  * a converged result is finite, satisfies the dynamics and lies within the limits that were set; a result that
    did not converge has a status and a reason.

The bugs it found have regression tests of their own at the end of the file (one minimal reproducer each; those
that used to kill the interpreter run in a subprocess), and the property tests cover their inputs. For a crash
hunt: KIDO_FUZZ_EXAMPLES=n runs n examples per property, KIDO_FUZZ_RANDOM=1 draws new ones each run (CI is
derandomized), and KIDO_FUZZ_LOG=path writes every call to path (flushed) before making it, so the last line names
the input that crashed.
"""

import math
import os
import resource
import subprocess
import sys
import textwrap

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from hypothesis.stateful import RuleBasedStateMachine, initialize, rule

import kido
from reference_ocp import TWO_LINK_URDF

EXAMPLES = int(os.environ.get("KIDO_FUZZ_EXAMPLES", "0"))
_LOG = open(os.environ["KIDO_FUZZ_LOG"], "a") if os.environ.get("KIDO_FUZZ_LOG") else None


def fuzz(max_examples, **kwargs):
    return settings(
        max_examples=EXAMPLES or max_examples,
        deadline=None,
        derandomize=not os.environ.get("KIDO_FUZZ_RANDOM"),
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much],
        **kwargs,
    )


ROBOT = kido.Robot.from_urdf_string(TWO_LINK_URDF)
NQ = NV = 2
Q_REF = np.array([0.5, -0.3])
PANDA = kido.robots.load("panda")
PANDA_Q = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
STATUSES = {"converged", "max_iterations", "line_search_failed", "numerical_failure", "infeasible"}

#: The documented ranges of every SolverOptions field (README, SolverOptions::check); bool fields take bools.
OPTION_RANGES = {
    "max_iterations": lambda x: x >= 0,
    "kkt_tolerance": lambda x: 0 < x < math.inf,
    "threads": lambda x: 1 <= x <= kido.SolverOptions.max_threads,
    "slow_contraction": lambda x: 0 < x < 1,
    "barrier_init": lambda x: 0 < x < math.inf,
    "barrier_kkt_factor": lambda x: 0 < x < math.inf,
    "barrier_decrease": lambda x: 0 < x < 1,
    "barrier_superlinear": lambda x: 1 < x < 2,
    "fraction_to_boundary": lambda x: 0 < x < 1,
    "armijo": lambda x: 0 < x < 0.5,
    "backtracking": lambda x: 0 < x < 1,
    "min_step": lambda x: 0 < x < 1,
}
INT_OPTIONS = {"max_iterations", "threads"}
BOOL_OPTIONS = ["verbose", "line_search", "exact_hessian", "switch_to_exact_hessian"]


def log(*what):
    if _LOG:
        _LOG.write(" ".join(_short(w) for w in what) + "\n")
        _LOG.flush()
        os.fsync(_LOG.fileno())


def _short(x):
    if isinstance(x, np.ndarray):
        flags = "F" if x.flags.f_contiguous and not x.flags.c_contiguous else ""
        flags += "" if x.flags.c_contiguous or x.flags.f_contiguous else "strided"
        return f"ndarray({x.dtype}, {x.shape}, {flags}, {np.array2string(x.ravel()[:8], precision=3)})"
    return repr(x)[:200]


def attempt(what, fn, *args, **kwargs):
    """fn(*args, **kwargs) -> (True, value), or (False, exception) if it raised ValueError or TypeError with a
    message. Any other exception propagates and fails the test."""
    log(what, *args, *(f"{k}={_short(v)}" for k, v in kwargs.items()))
    try:
        return True, fn(*args, **kwargs)
    except (ValueError, TypeError) as e:
        message = str(e).strip()
        assert message, f"{what}: {type(e).__name__} without a message"
        # A sentence, not a bare C++ exception text ("std::bad_cast", "vector::reserve").
        assert " " in message and not message.startswith("std::"), f"{what}: {type(e).__name__}({message!r})"
        return False, e


# ---------------------------------------------------------------------------------------------------------------
# Strategies: values, arrays in every dtype, shape and layout

SPECIAL = [0.0, -0.0, 1.0, -1.0, 0.5, 1e-8, 5e-324, 1e-300, -1e-300, 1e300, -1e300, 1.7e308, math.inf]
SPECIAL += [-math.inf]
FLOATS = st.one_of(
    st.sampled_from(SPECIAL + [math.nan]),
    st.floats(-10, 10),
    st.floats(allow_nan=True, allow_infinity=True),
)
FINITE = st.one_of(st.sampled_from([0.0, -0.0, 1.0, -1.0, 1e-300, 1e300, -1e300]), st.floats(-10, 10))
SMALL_FLOATS = st.floats(-3, 3)
REAL_DTYPES = [np.float64, np.float32, np.int64, np.int32, np.uint8, np.bool_]
OTHER_DTYPES = [np.complex128, object]


def _elements(dtype):
    if dtype == np.float64 or dtype is object:
        return FLOATS
    if dtype == np.float32:
        return st.one_of(
            st.sampled_from([0.0, 1.0, -1e-30, 1e30, math.inf, -math.inf, math.nan]), st.floats(width=32)
        )
    if dtype == np.complex128:
        return st.complex_numbers(allow_nan=True, allow_infinity=True)
    if dtype == np.bool_:
        return st.booleans()
    info = np.iinfo(dtype)
    return st.one_of(
        st.integers(-3, 3).filter(lambda i: info.min <= i <= info.max), st.integers(info.min, info.max)
    )


def _strided(a):
    """The same values in a non-contiguous view (every other element of a bigger array, along the last axis)."""
    if a.ndim == 0:
        return a
    big = np.zeros(a.shape[:-1] + (2 * a.shape[-1],), dtype=a.dtype)
    big[..., ::2] = a
    return big[..., ::2]


def _cast(a, dtype):
    """float64 values in another dtype: float32 rounds (1e300 becomes inf), integers only where all are finite."""
    with np.errstate(all="ignore"):
        if dtype == np.float32:
            return a.astype(np.float32)
        if np.dtype(dtype).kind in "iu" and np.isfinite(a).all():
            info = np.iinfo(dtype)
            return np.clip(np.round(a), info.min, info.max).astype(dtype)
        return a


@st.composite
def arrays(draw, shape, dtypes=REAL_DTYPES + OTHER_DTYPES, elements=None):
    """An array of the given shape in a random dtype and layout (C, Fortran for 2-d, strided); with `elements`,
    float64 values drawn from them, then cast to the dtype."""
    dtype = draw(st.sampled_from(dtypes))
    if elements is None:
        a = draw(hnp.arrays(dtype, shape, elements=_elements(dtype)))
    else:
        a = _cast(draw(hnp.arrays(np.float64, shape, elements=elements)), dtype)
    layout = draw(st.sampled_from(["C", "F", "strided"]))
    if layout == "F":
        a = np.asfortranarray(a)
    elif layout == "strided":
        a = _strided(a)
    return a


def vector_arguments(n, elements=None, dtypes=REAL_DTYPES + OTHER_DTYPES):
    """What a user might pass where kido wants a float vector of size n: mostly the right size, else a wrong
    size, a 0-d or 2-d array, or no array at all."""
    shapes = st.sampled_from([(n,)] * 6 + [(n + 1,), (max(n - 1, 0),), (0,), (), (n, 1), (1, n), (n, n)])
    others = st.one_of(
        st.none(),
        st.text(max_size=3),
        st.lists(st.floats(-3, 3), min_size=n, max_size=n),
        st.tuples(*[st.floats(-3, 3)] * n),
        st.floats(allow_nan=True),
        st.integers(-5, 5),
        st.builds(object),
    )
    return st.one_of(shapes.flatmap(lambda s: arrays(s, dtypes=dtypes, elements=elements)), others)


def real_vector(x):
    """x as the float64 vector kido sees, or None where x is no real 1-d array (then an error is the answer)."""
    if isinstance(x, np.ndarray) and x.dtype.kind in "biuf" and x.ndim == 1:
        return x.astype(np.float64)
    return None


def check_vector_call(what, call, x, size, valid=np.isfinite, hints=("nan", "inf", ">= 0"), optional=False):
    """The contract of an entry point taking a float vector of `size`: a real 1-d array of the right size whose
    entries are `valid` is accepted in any dtype and layout; a wrong size or an invalid entry raises ValueError
    naming the problem; anything else raises ValueError or TypeError. Weights (valid=nonnegative) also take a
    Python number for every entry; optional arguments take None. Returns the call's success."""
    ok, out = attempt(what, call, x)
    v = real_vector(x)
    if optional and x is None:  # the default (an empty array is a size error like any other size)
        assert ok, (what, out)
        return ok
    if valid is nonnegative and isinstance(x, (int, float)) and not isinstance(x, np.generic):
        assert ok == (math.isfinite(x) and x >= 0), (what, x, out)
        return ok
    if v is None:
        if ok:  # a list or tuple may be converted; then its values must have been valid
            v = np.asarray(x, dtype=float) if isinstance(x, (list, tuple)) else None
            assert v is not None and v.shape == (size,) and valid(v).all(), f"{what} accepted {x!r}"
        return ok
    if v.size == size and valid(v).all():
        assert ok, f"{what} rejected a valid argument {_short(x)}: {out}"
    else:
        assert not ok and isinstance(out, ValueError), f"{what} accepted or mistyped {_short(x)}: {out}"
        message = str(out).lower()
        if v.size != size:
            assert "size" in message or "shape" in message or str(size) in message, (what, message)
        else:
            assert any(h in message for h in hints), (what, message)
    return ok


def nonnegative(v):
    return np.isfinite(v) & (v >= 0)


# ---------------------------------------------------------------------------------------------------------------
# Problems


def base_problem(robot=ROBOT, N=3, T=0.3, q0=None, v0=None, torque_weight=1e-3):
    q_ref = PANDA_Q + 0.2 if robot.nq == PANDA.nq else Q_REF
    problem = kido.Problem(robot, T, N)
    problem.set_initial_state(
        np.zeros(robot.nq) if q0 is None else q0, np.zeros(robot.nv) if v0 is None else v0
    )
    problem.add_running_cost(kido.ConfigurationCost(robot, 1.0, q_ref))
    problem.add_running_cost(kido.TorqueCost(robot, torque_weight))
    problem.add_terminal_cost(kido.ConfigurationCost(robot, 1.0, q_ref))
    return problem


def contact_problem():
    problem = base_problem()
    problem.add_contact("tip", "point", q=np.zeros(NQ))
    return problem


def violation(x, lower, upper):
    """Largest violation of lower <= x <= upper, relative to max(1, |bound|)."""
    with np.errstate(invalid="ignore", over="ignore"):
        lo = np.where(np.isfinite(lower), (lower - x) / np.maximum(1, np.abs(lower)), 0)
        hi = np.where(np.isfinite(upper), (x - upper) / np.maximum(1, np.abs(upper)), 0)
    return max(0.0, float(np.max(lo, initial=0)), float(np.max(hi, initial=0)))


def check_result(what, problem, result, limits=(), options=None):
    """The properties of any solve() result: a status and a reason; if converged, finite trajectories that
    satisfy the dynamics, and every limit in `limits` ((kind, stages, lower/upper or C/d)) to 1e-8."""
    N, robot = problem.N, problem.robot
    assert result.status in STATUSES, (what, result.status)
    assert result.converged == (result.status == "converged")
    assert isinstance(result.reason, str) and result.reason.strip(), (what, result.status, result.reason)
    assert result.q.shape == (N + 1, robot.nq) and result.v.shape == (N + 1, robot.nv)
    assert result.a.shape == (N, robot.nv) and result.u.shape == (N, robot.nv)
    if options is not None:
        assert 0 <= result.iterations <= options.max_iterations
    if not result.converged:
        return
    tolerance = options.kkt_tolerance if options is not None else 1e-8
    assert result.kkt_error <= tolerance, (what, result.kkt_error)
    # The KKT error weighs the inverse dynamics (2) and the inequalities (7) by Δτ (README), but converged also
    # means the largest violation and |u - ID(q, v, a)| (l2 over the stages) are at most kkt_tolerance by
    # themselves, whatever Δτ (1e-8 here at least: numpy recomputes them in another order).
    primal = dynamics = max(tolerance, 1e-8)
    for name in ("q", "v", "a", "u", "beta", "lam", "gamma", "torque_gain", "acceleration_gain"):
        assert np.isfinite(getattr(result, name)).all(), f"{what}: converged with non-finite {name}"
    for name in ("cost", "kkt_error", "max_violation", "primal_residual", "dual_residual"):
        assert np.isfinite(getattr(result, name)), f"{what}: converged with non-finite {name}"
    assert all(np.isfinite(s).all() and (s >= 0).all() for s in result.s), what
    assert all(np.isfinite(nu).all() and (nu >= 0).all() for nu in result.nu), what
    assert result.max_violation <= primal, (what, result.max_violation)
    if robot.nq == robot.nv and not problem.contact_frames:
        dt = problem.dt
        np.testing.assert_allclose(result.q[0], problem.q0, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(result.v[0], problem.v0, rtol=1e-12, atol=1e-12)
        # The equalities, relative to the size of what they compare (u can be 1e10 where q0 is huge).
        q_next, v_next = result.q[:-1] + dt * result.v[:-1], result.v[:-1] + dt * result.a
        assert np.abs(result.q[1:] - q_next).max() <= 1e-8 * (1 + np.abs(q_next).max()), f"{what}: q_i+1"
        assert np.abs(result.v[1:] - v_next).max() <= 1e-8 * (1 + np.abs(v_next).max()), f"{what}: v_i+1"
        for i in range(N):
            u = robot.rnea(result.q[i], result.v[i], result.a[i])
            error = np.abs(result.u[i] - u).max()
            # Round-off: the RNEA's inner forces on this unit-size arm grow as |v|² and |a| even where u is
            # small (v = 1e6: 1e12 N, so the solver's and numpy's sums of them differ by ~1e-5).
            roundoff = 1e-15 * (np.abs(result.v[i]).max() ** 2 + np.abs(result.a[i]).max())
            bound = max(1e-6 * (1 + np.abs(u).max()), roundoff, dynamics)
            assert error <= bound, f"{what}: u_{i} off ID(q, v, a) by {error:.3g}"
    for kind, stages, first, second in limits:
        for i in stages:
            if kind == "affine":
                y = np.concatenate([result.q[i], result.v[i]] + ([result.a[i], result.u[i]] if i < N else []))
                y = y[: first.shape[1]]
                worst = violation(first @ y, np.full(len(second), -np.inf), second)
            else:
                x = {
                    "torque": result.u,
                    "velocity": result.v,
                    "position": result.q,
                    "acceleration": result.a,
                }[kind]
                worst = violation(x[i], first, second)
            assert worst <= primal, (
                f"{what}: converged with {kind} limits violated by {worst:.3g} at stage {i}"
            )


# ---------------------------------------------------------------------------------------------------------------
# 1. Every vector argument: shapes, dtypes, layouts, NaN/inf


def _set(obj, name):
    return lambda x: setattr(obj, name, x)


def _vector_entry_points():
    """(name, size, call(x), valid entries) for every entry point that takes a float vector."""
    z = np.zeros(NV)
    contacts = kido.ContactSet(ROBOT, [("tip", kido.ContactType.Point3D)])
    torque, config = kido.TorqueCost(ROBOT, 1.0), kido.ConfigurationCost(ROBOT, 1.0, Q_REF)
    position = kido.FramePositionCost(ROBOT, "tip", 1.0, np.zeros(3))
    placement = kido.FramePlacementCost(ROBOT, "tip", 1.0, np.eye(4))
    frame_velocity = kido.FrameVelocityCost(ROBOT, "tip", 1.0, np.zeros(6))
    com = kido.CenterOfMassCost(ROBOT, 1.0, np.zeros(3))
    affine = kido.AffineInequality(ROBOT, np.ones((1, 4 * NV)), np.ones(1))
    with_contact = contact_problem()
    force = kido.ContactForceCost(with_contact, "tip", 1.0, np.zeros(3))
    fin, nonneg = np.isfinite, nonnegative
    f0 = np.zeros(3)
    mpc = kido.MPC(base_problem())  # its calls interleave with rejected ones: it must stay usable
    mpc.init(0.0, z, z)
    clock = iter(range(1, 10**9))
    return [
        ("MPC.update(q)", NQ, lambda x: mpc.update(1e-3 * next(clock), x, z), fin),
        ("MPC.update(v)", NV, lambda x: mpc.update(1e-3 * next(clock), z, x), fin),
        ("MPC.control(q)", NQ, lambda x: mpc.control(mpc.time, x, z), fin),
        ("MPC.control(v)", NV, lambda x: mpc.control(mpc.time, z, x), fin),
        ("MPC.init(q)", NQ, lambda x: kido.MPC(base_problem()).init(0.0, x, z), fin),
        ("Problem.set_initial_state(q0)", NQ, lambda x: base_problem().set_initial_state(x, z), fin),
        ("Problem.set_initial_state(v0)", NV, lambda x: base_problem().set_initial_state(z, x), fin),
        ("ConfigurationCost(reference)", NQ, lambda x: kido.ConfigurationCost(ROBOT, 1.0, x), fin),
        ("ConfigurationCost(weight)", NV, lambda x: kido.ConfigurationCost(ROBOT, x, Q_REF), nonneg),
        ("VelocityCost(reference)", NV, lambda x: kido.VelocityCost(ROBOT, 1.0, x), fin),
        ("AccelerationCost(reference)", NV, lambda x: kido.AccelerationCost(ROBOT, 1.0, x), fin),
        ("AccelerationCost(weight)", NV, lambda x: kido.AccelerationCost(ROBOT, x), nonneg),
        ("TorqueCost(reference)", NV, lambda x: kido.TorqueCost(ROBOT, 1.0, x), fin),
        ("TorqueCost.reference =", NV, _set(torque, "reference"), fin),
        ("TorqueCost.weight =", NV, _set(torque, "weight"), nonneg),
        ("ConfigurationCost.reference =", NQ, _set(config, "reference"), fin),
        ("FramePositionCost(reference)", 3, lambda x: kido.FramePositionCost(ROBOT, "tip", 1.0, x), fin),
        (
            "FramePositionCost(weight)",
            3,
            lambda x: kido.FramePositionCost(ROBOT, "tip", x, np.zeros(3)),
            nonneg,
        ),
        ("FramePositionCost.reference =", 3, _set(position, "reference"), fin),
        (
            "FramePlacementCost(weight)",
            6,
            lambda x: kido.FramePlacementCost(ROBOT, "tip", x, np.eye(4)),
            nonneg,
        ),
        ("FramePlacementCost.weight =", 6, _set(placement, "weight"), nonneg),
        ("FrameVelocityCost(reference)", 6, lambda x: kido.FrameVelocityCost(ROBOT, "tip", 1.0, x), fin),
        ("FrameVelocityCost.reference =", 6, _set(frame_velocity, "reference"), fin),
        ("CenterOfMassCost(reference)", 3, lambda x: kido.CenterOfMassCost(ROBOT, 1.0, x), fin),
        ("CenterOfMassCost.weight =", 3, _set(com, "weight"), nonneg),
        ("ContactForceCost(reference)", 3, lambda x: kido.ContactForceCost(with_contact, "tip", 1.0, x), fin),
        ("ContactForceCost.reference =", 3, _set(force, "reference"), fin),
        ("AffineInequality(d)", 1, lambda x: kido.AffineInequality(ROBOT, np.ones((1, 4 * NV)), x), fin),
        ("AffineInequality.d =", 1, _set(affine, "d"), fin),
        ("Robot.rnea(q)", NQ, lambda x: ROBOT.rnea(x, z, z), fin),
        ("Robot.rnea(a)", NV, lambda x: ROBOT.rnea(z, z, x), fin),
        ("Robot.rnea_derivatives(v)", NV, lambda x: ROBOT.rnea_derivatives(z, x, z), fin),
        ("Robot.gravity_torque(q)", NQ, lambda x: ROBOT.gravity_torque(x), fin),
        ("Robot.forward_dynamics(tau)", NV, lambda x: ROBOT.forward_dynamics(z, z, x), fin),
        ("Robot.forward_dynamics(q)", NQ, lambda x: ROBOT.forward_dynamics(x, z, z), fin),
        ("Robot.difference(q0)", NQ, lambda x: ROBOT.difference(x, z), fin),
        ("Robot.difference_jacobians(q1)", NQ, lambda x: ROBOT.difference_jacobians(z, x), fin),
        ("Robot.integrate(dv)", NV, lambda x: ROBOT.integrate(z, x), fin),
        ("Robot.integrate_jacobians(q)", NQ, lambda x: ROBOT.integrate_jacobians(x, z), fin),
        ("Robot.frame_placement(q)", NQ, lambda x: ROBOT.frame_placement(x, "tip"), fin),
        ("Robot.center_of_mass(q)", NQ, lambda x: ROBOT.center_of_mass(x), fin),
        ("Robot.center_of_mass_jacobian(q)", NQ, lambda x: ROBOT.center_of_mass_jacobian(x), fin),
        ("Robot.check_configuration(q)", NQ, lambda x: ROBOT.check_configuration(x), fin),
        ("Robot.with_locked_joints(q)", NQ, lambda x: ROBOT.with_locked_joints(["joint2"], x), fin),
        (
            "Robot.from_urdf_string(locked_configuration)",
            NQ,
            lambda x: kido.Robot.from_urdf_string(TWO_LINK_URDF, ["joint2"], x),
            fin,
        ),
        (
            "contact_inverse_dynamics(v)",
            NV,
            lambda x: kido.contact_inverse_dynamics(ROBOT, contacts, z, x, z, f0),
            fin,
        ),
        (
            "contact_inverse_dynamics(f)",
            3,
            lambda x: kido.contact_inverse_dynamics(ROBOT, contacts, z, z, z, x),
            fin,
        ),
        (
            "contact_inverse_dynamics_derivatives(f)",
            3,
            lambda x: kido.contact_inverse_dynamics_derivatives(ROBOT, contacts, z, z, z, x),
            fin,
        ),
        ("contact_residual(q)", NQ, lambda x: kido.contact_residual(ROBOT, contacts, x, z, z, 1.0, 1.0), fin),
        ("contact_jacobian(q)", NQ, lambda x: kido.contact_jacobian(ROBOT, contacts, x), fin),
        (
            "ContactSet.set_references_from_configuration(q)",
            NQ,
            lambda x: contacts.set_references_from_configuration(ROBOT, x),
            fin,
        ),
        ("Robot.normalize(q)", NQ, lambda x: ROBOT.normalize(x), fin),
        ("ContactSet.set_reference_position(p)", 3, lambda x: contacts.set_reference_position(0, x), fin),
    ]


# The strategies draw names, and every example builds its own objects: kido objects held by hypothesis' strategy
# caches would outlive the module and make nanobind report leaks at exit.
VECTOR_ENTRY_NAMES = [entry[0] for entry in _vector_entry_points()]
#: Arguments with a default: None is valid (an empty array is not: test_empty_array_is_not_a_default).
OPTIONAL = {
    "VelocityCost(reference)",
    "AccelerationCost(reference)",
    "TorqueCost(reference)",
    "Robot.with_locked_joints(q)",
    "Robot.from_urdf_string(locked_configuration)",
}


@fuzz(400)
@given(st.sampled_from(VECTOR_ENTRY_NAMES), st.data())
def test_vector_arguments(name, data):
    """Every entry point that takes a float vector, with arguments of every shape, dtype, layout and value."""
    _, size, call, valid = next(entry for entry in _vector_entry_points() if entry[0] == name)
    check_vector_call(name, call, data.draw(vector_arguments(size)), size, valid, optional=name in OPTIONAL)


def _finite_number(x):
    """math.isfinite, also for ints beyond the double range (which it cannot convert)."""
    try:
        return math.isfinite(x)
    except OverflowError:
        return False


@fuzz(200)
@given(
    st.sampled_from(
        ["ConfigurationCost", "VelocityCost", "TorqueCost", "AccelerationCost", "FramePositionCost"]
    ),
    st.one_of(
        st.sampled_from([0, 1, -1, True, False, 2**53, -(2**63), 10**400, -(10**400), 2**1024]),
        st.integers(-(2**63), 2**63),
        st.integers(),
        FLOATS,
        st.builds(np.float64, FLOATS),
        st.builds(np.float32, st.floats(width=32)),
        st.builds(np.int64, st.integers(-5, 5)),
        st.none(),
        st.text(max_size=2),
    ),
)
def test_scalar_weights(cost, weight):
    """A scalar weight sets every entry: accepted iff finite and >= 0, a ValueError that says so otherwise;
    numpy scalars other than float64 may raise TypeError."""
    make = {
        "ConfigurationCost": lambda w: kido.ConfigurationCost(ROBOT, w, Q_REF),
        "FramePositionCost": lambda w: kido.FramePositionCost(ROBOT, "tip", w, np.zeros(3)),
    }.get(cost, lambda w: getattr(kido, cost)(ROBOT, w))
    ok, out = attempt(cost, make, weight)
    python_number = isinstance(weight, (int, float)) and not isinstance(weight, np.floating | np.integer)
    python_number |= isinstance(weight, np.float64)
    if python_number and _finite_number(weight) and weight >= 0:
        assert ok, out
        assert np.all(out.weight == float(weight))
    elif python_number:
        assert not ok and isinstance(out, ValueError) and (">= 0" in str(out) or "NaN" in str(out)), out
    elif ok:  # a numpy scalar, if accepted, must be valid
        assert math.isfinite(float(weight)) and float(weight) >= 0


# ---------------------------------------------------------------------------------------------------------------
# 2. Matrices: AffineInequality C, placements, initial guesses


@fuzz(250)
@given(st.integers(0, 3), st.sampled_from([2 * NV, 4 * NV, 3 * NV, NV, 0]), st.data())
def test_affine_inequality_matrices(rows, cols, data):
    C = data.draw(
        st.one_of(
            arrays((rows, cols)),
            arrays((rows * cols,)),
            arrays(()),
            st.lists(st.lists(st.floats(-1, 1), min_size=cols, max_size=cols), min_size=rows, max_size=rows),
        )
    )
    d = np.ones(max(rows, 1))
    ok, out = attempt("AffineInequality", kido.AffineInequality, ROBOT, C, d)
    if isinstance(C, np.ndarray) and C.dtype.kind in "biuf" and C.ndim == 2:
        valid = rows >= 1 and cols in (2 * NV, 4 * NV) and np.isfinite(C.astype(float)).all()
        assert ok == valid, (C, out)
        if ok:
            np.testing.assert_array_equal(out.C, C.astype(float))
            assert out.dimension == rows
    elif ok:
        assert np.asarray(C).shape == (rows, cols) and rows >= 1 and cols in (2 * NV, 4 * NV)


def rotations():
    return (
        st.tuples(*[st.floats(-1, 1)] * 4)
        .filter(lambda q: np.linalg.norm(q) > 0.1)
        .map(lambda q: pin.Quaternion(*(np.array(q) / np.linalg.norm(q))).matrix())
    )


@st.composite
def placements(draw):
    """A pinocchio.SE3, a 4x4 homogeneous matrix (a rotation or not) in any dtype and layout, or garbage."""
    kind = draw(st.sampled_from(["se3", "rigid", "rigid", "random", "shape", "other"]))
    if kind == "se3":
        return pin.SE3(draw(rotations()), np.array(draw(st.tuples(FINITE, FINITE, FINITE))))
    if kind == "rigid":
        M = np.eye(4)
        M[:3, :3] = draw(rotations())
        M[:3, 3] = draw(st.tuples(FLOATS, FLOATS, FLOATS))
        layout = draw(
            st.sampled_from([lambda M: M, np.asfortranarray, _strided, lambda M: _cast(M, np.float32)])
        )
        return layout(M)
    if kind == "random":
        return draw(arrays((4, 4)))
    if kind == "shape":
        return draw(arrays(draw(st.sampled_from([(3, 4), (4,), (3,), (4, 4, 1), (), (6,)]))))
    return draw(st.one_of(st.none(), st.text(max_size=2), st.floats(), st.lists(st.floats(), max_size=4)))


def placement_validity(M):
    """True/False: kido must accept/reject it; None: either (borderline rotations, lists)."""
    if isinstance(M, pin.SE3):
        M = M.homogeneous
    if not (isinstance(M, np.ndarray) and M.dtype.kind in "biuf" and M.shape == (4, 4)):
        return None if isinstance(M, list) else False
    M = M.astype(float)
    if not np.isfinite(M).all():
        return False
    R = M[:3, :3]
    with np.errstate(over="ignore", invalid="ignore"):
        error = np.linalg.norm(R.T @ R - np.eye(3))
    if 1e-7 < error < 1e-5:
        return None
    return error <= 1e-6 and np.linalg.det(R) >= 0


@fuzz(250)
@given(
    placements(),
    st.sampled_from(
        ["FramePlacementCost", "FramePlacementCost.reference", "contact", "point", "ContactSet.reference"]
    ),
)
def test_placements(M, where):
    """A placement is accepted iff it is finite with a rotation block; a 3-vector also for a point contact."""
    if where == "ContactSet.reference":
        contacts = kido.ContactSet(ROBOT, [("tip", kido.ContactType.Surface6D)])
        ok, out = attempt(where, contacts.set_reference_placement, 0, M)
    elif where == "FramePlacementCost":
        ok, out = attempt(where, kido.FramePlacementCost, ROBOT, "tip", 1.0, M)
    elif where == "FramePlacementCost.reference":
        cost = kido.FramePlacementCost(ROBOT, "tip", 1.0, np.eye(4))
        ok, out = attempt(where, setattr, cost, "reference", M)
    elif where == "contact":
        problem = contact_problem()
        ok, out = attempt("set_contact_reference", problem.set_contact_reference, "tip", M)
    else:
        ok, out = attempt("add_contact(point)", base_problem().add_contact, "tip", "point", reference=M)
        if isinstance(M, np.ndarray) and M.shape == (3,) and M.dtype.kind in "biuf":
            assert ok == bool(np.isfinite(M.astype(float)).all()), out
            return
    valid = placement_validity(M)
    if valid is not None:
        assert ok == valid, (where, _short(M), out)


def _guess_arguments(rows, cols):
    shapes = st.sampled_from(
        [(rows, cols)] * 5
        + [(rows + 1, cols), (rows - 1, cols), (rows, cols + 1), (cols, rows), (rows * cols,)]
        + [(), (0, cols), (rows, cols, 1)]
    )
    return st.one_of(
        shapes.flatmap(lambda s: arrays(s, elements=st.one_of(SMALL_FLOATS, FLOATS))),
        st.none(),
        st.lists(st.lists(SMALL_FLOATS, min_size=cols, max_size=cols), min_size=rows, max_size=rows),
    )


@fuzz(200)
@given(st.integers(1, 6), st.data())
def test_initial_guess(N, data):
    """set_initial_guess: (N+1, n) for q, v and (N, nv) for a, u, finite, in any real dtype and layout; then
    solve() returns a proper result from there."""
    problem = base_problem(N=N)
    options = kido.SolverOptions()
    options.max_iterations = 50
    solver = kido.Solver(problem, options)
    guess = {
        name: data.draw(_guess_arguments(rows, NV), label=name)
        for name, rows in (("q", N + 1), ("v", N + 1), ("a", N), ("u", N))
        if data.draw(st.booleans(), label=f"give {name}")
    }
    ok, out = attempt("set_initial_guess", solver.set_initial_guess, **guess)
    expected = True
    for name, x in guess.items():
        rows = N + 1 if name in "qv" else N
        if x is None:
            continue
        if not (isinstance(x, np.ndarray) and x.dtype.kind in "biuf" and x.ndim == 2):
            expected = None if isinstance(x, list) and expected is not False else False
            continue
        if x.shape != (rows, NV) or not np.isfinite(x.astype(float)).all():
            expected = False
    if expected is not None:
        assert ok == expected, (guess, out)
    if ok:
        check_result("after set_initial_guess", problem, solver.solve(), options=options)


# ---------------------------------------------------------------------------------------------------------------
# 3. Bounds of the box constraints: random finite/infinite patterns, lower > upper


def bound_entries():
    return st.one_of(
        st.sampled_from([-math.inf, math.inf, math.nan, 0.0, 1e-300, -1e300, 1e300]), st.floats(-50, 50)
    )


BOXES = {
    "TorqueLimits": kido.TorqueLimits,
    "VelocityLimits": kido.VelocityLimits,
    "PositionLimits": kido.PositionLimits,
    "AccelerationLimits": kido.AccelerationLimits,
}


def bounds_validity(lower, upper):
    """None if valid, else the words a ValueError should contain."""
    if lower.shape != (NV,) or upper.shape != (NV,):
        return ("size",)
    if (
        np.isnan(lower).any()
        or np.isnan(upper).any()
        or (lower == math.inf).any()
        or (upper == -math.inf).any()
    ):
        return ("nan", "inf")
    if (lower > upper).any():
        return ("infeasible",)
    return None


@fuzz(400)
@given(
    st.sampled_from(sorted(BOXES)),
    vector_arguments(NV, elements=bound_entries(), dtypes=[np.float64, np.float32, np.int64]),
    vector_arguments(NV, elements=bound_entries(), dtypes=[np.float64, np.float32, np.int64]),
    st.booleans(),
)
def test_box_bounds(kind, lower, upper, via_set_bounds):
    """lower/upper of every box constraint, at construction or through set_bounds: accepted iff sizes nv, no NaN,
    -inf only below and +inf only above, lower <= upper; the ValueError says which of these failed."""
    lo, hi = real_vector(lower), real_vector(upper)
    if via_set_bounds:
        box = BOXES[kind](ROBOT, lower=-np.ones(NV), upper=np.ones(NV))
        ok, out = attempt(f"{kind}.set_bounds", box.set_bounds, lower, upper)
    else:
        ok, out = attempt(kind, BOXES[kind], ROBOT, lower=lower, upper=upper)
    if lo is None or hi is None:
        return  # ValueError or TypeError, or a converted list; attempt() checked the message
    problem = bounds_validity(lo, hi)
    if problem is None and via_set_bounds and not (np.isfinite(lo).all() and np.isfinite(hi).all()):
        problem = ("finite",)  # set_bounds keeps which entries are finite
    if problem is None:
        assert ok, (lower, upper, out)
        box = box if via_set_bounds else out
        np.testing.assert_array_equal(box.lower, lo)
        np.testing.assert_array_equal(box.upper, hi)
        assert box.dimension == np.isfinite(lo).sum() + np.isfinite(hi).sum()
    else:
        assert not ok and isinstance(out, ValueError), (lower, upper, out)
        assert any(word in str(out).lower() for word in problem), (problem, str(out))


# ---------------------------------------------------------------------------------------------------------------
# 4. Horizons, stage indices, wrong argument types

MAX_N = kido.Problem.max_stages


@fuzz(300)
@given(
    st.one_of(FLOATS, st.integers(-3, 3), st.none(), st.text(max_size=2)),
    st.one_of(
        st.integers(-3, 12),
        st.sampled_from([-(2**31), 2**31, 2**64, -(2**63), 2**31 - 1, 10**9, MAX_N, MAX_N + 1]),
        st.integers(-(2**31), 2**31 - 1),
        st.floats(allow_nan=True),
        st.none(),
    ),
    st.sampled_from(["robot", None, "panda", 3, "pinocchio.Model"]),
)
def test_horizon_arguments(T, N, robot):
    """Problem(robot, T, N) accepts 1 <= N <= Problem.max_stages, finite T > 0 and T / N at least
    Problem.min_time_step, nothing else; the default Baumgarte gains (time constant 4 Δτ) are finite."""
    robot = {"robot": ROBOT, "pinocchio.Model": pin.Model()}.get(robot, robot)
    ok, out = attempt("Problem", kido.Problem, robot, T, N)
    well_typed = isinstance(robot, kido.Robot) and isinstance(N, int) and isinstance(T, (int, float))
    if well_typed and math.isfinite(T) and T > 0 and 1 <= N <= MAX_N:
        assert ok == (T / N >= kido.Problem.min_time_step), (T, N, out)
        if ok:
            assert out.N == N and out.T == T and out.dt == pytest.approx(T / N)
            assert all(math.isfinite(g) and g >= 0 for g in out.baumgarte_gains), out.baumgarte_gains
        else:
            assert "time step" in str(out) and "horizon T" in str(out), out
    else:
        assert not ok, (T, N, robot)
        if well_typed and abs(N) < 2**31:
            assert isinstance(out, ValueError) and ("N must" in str(out) or "horizon T" in str(out)), out


@fuzz(300)
@given(st.integers(1, 6), st.integers(-(2**31), 2**31 - 1) | st.integers(-3, 8), st.data())
def test_stage_indices(N, stage, data):
    """Every method taking a stage index: 0 <= stage < N (0 <= stage <= N for num_inequalities, num_forces and
    num_equalities, which count the terminal stage N too); out of range a ValueError naming the stage."""
    problem = base_problem(N=N)
    problem.add_contact("tip", "point", q=np.zeros(NQ))
    calls = {  # name: (call, last valid stage)
        "add_running_cost": (
            lambda: problem.add_running_cost(kido.TorqueCost(ROBOT, 1.0), stage=stage),
            N - 1,
        ),
        "add_running_constraint": (
            lambda: problem.add_running_constraint(kido.TorqueLimits(ROBOT), stage=stage),
            N - 1,
        ),
        "set_contact_active": (lambda: problem.set_contact_active(stage, "tip", False), N - 1),
        "set_contact_status": (lambda: problem.set_contact_status(stage, [False]), N - 1),
        "num_running_costs": (lambda: problem.num_running_costs(stage), N - 1),
        "contact_status": (lambda: problem.contact_status(stage), N - 1),
        "num_inequalities": (lambda: problem.num_inequalities(stage), N),
        "num_forces": (lambda: problem.num_forces(stage), N),
        "num_equalities": (lambda: problem.num_equalities(stage), N),
    }
    name = data.draw(st.sampled_from(sorted(calls)))
    call, last = calls[name]
    ok, out = attempt(name, call)
    assert ok == (0 <= stage <= last), (name, stage, out)
    if not ok:
        assert isinstance(out, ValueError) and "stage" in str(out) and str(last) in str(out), out
    valid_stage = data.draw(st.integers(0, N - 1))
    assert problem.num_running_costs(valid_stage) >= 2
    assert problem.num_inequalities(valid_stage) >= 0 and problem.num_inequalities(N) == 0
    assert problem.num_forces(valid_stage) in (0, 3) and problem.num_forces(N) == 0
    assert problem.num_equalities(valid_stage) == problem.num_forces(valid_stage)
    assert problem.num_equalities(N) == 0
    assert len(problem.contact_status(valid_stage)) == 1


# ---------------------------------------------------------------------------------------------------------------
# 5. Solver options: every field, in and out of range, wrong types

MAX_THREADS = kido.SolverOptions.max_threads
#: The options that take one of a few names.
ENUM_OPTIONS = {
    "barrier_update": ("monotone", "fixed", "adaptive"),
    "line_search_method": ("merit", "filter"),
}


def option_values(field):
    if field in BOOL_OPTIONS:
        return st.one_of(st.booleans(), st.integers(0, 2), st.none(), st.text(max_size=2))
    if field in ENUM_OPTIONS:
        return st.one_of(
            st.sampled_from(list(ENUM_OPTIONS[field]) + [ENUM_OPTIONS[field][0].title(), "", "sometimes"]),
            st.integers(),
            st.none(),
        )
    if field in INT_OPTIONS:
        # A valid max_iterations stays small: with random options a solve may progress slowly, and must end
        # (large counts: test_large_iteration_and_thread_counts, with the other options at their defaults).
        if field == "max_iterations":
            valid = st.integers(1, 60)
        else:
            valid = st.one_of(
                st.integers(1, 3), st.sampled_from([MAX_THREADS, MAX_THREADS + 1, 5000, 2**31 - 1])
            )
        return st.one_of(
            st.integers(-(2**31), 0),
            valid,
            st.sampled_from([2**31, -(2**31) - 1, 2**64]),
            st.booleans(),
            FLOATS,
            st.none(),
        )
    return st.one_of(
        FLOATS, st.integers(-3, 3), st.none(), st.text(max_size=2), st.builds(np.float32, st.floats(width=32))
    )


def options_in_range(options):
    return all(check(getattr(options, name)) for name, check in OPTION_RANGES.items())


@fuzz(250)
@given(st.data(), st.integers(0, 3))
def test_solver_options(data, constraints):
    """Set a random subset of fields to random values: wrong types raise TypeError at once, out-of-range values
    ValueError when the solver is built (or its options assigned); in range, solve() returns a proper result."""
    options = kido.SolverOptions()
    options.max_iterations = 60
    fields = list(OPTION_RANGES) + BOOL_OPTIONS + list(ENUM_OPTIONS)
    for field in data.draw(st.lists(st.sampled_from(fields), max_size=6, unique=True), label="fields"):
        value = data.draw(option_values(field), label=field)
        ok, out = attempt(f"SolverOptions.{field} =", setattr, options, field, value)
        if field in ENUM_OPTIONS:
            assert ok == (value in ENUM_OPTIONS[field]), (field, value, out)
            assert isinstance(out, TypeError) or ok or ENUM_OPTIONS[field][0] in str(out)
        elif field in BOOL_OPTIONS:
            assert ok == isinstance(value, bool), (field, value)
        elif field in INT_OPTIONS:
            assert ok == (isinstance(value, int) and -(2**31) <= value < 2**31), (field, value)
        elif isinstance(value, (int, float, np.floating)) and not isinstance(value, bool):
            assert ok and (getattr(options, field) == value or math.isnan(value)), (field, value)
    problem = base_problem(N=data.draw(st.integers(1, 5), label="N"))
    limits = []
    for k in range(constraints):
        u = float(data.draw(st.floats(0.5, 20), label=f"u_max{k}"))
        problem.add_running_constraint(kido.TorqueLimits(ROBOT, lower=-np.full(NV, u), upper=np.full(NV, u)))
        limits.append(("torque", range(problem.N), -np.full(NV, u), np.full(NV, u)))
    ok, solver = attempt("Solver", kido.Solver, problem, options)
    assert ok == options_in_range(options), (repr(options), solver)
    if not ok:
        assert isinstance(solver, ValueError) and "kido.SolverOptions" in str(solver)
        existing = kido.Solver(problem)
        ok, out = attempt("Solver.options =", setattr, existing, "options", options)
        assert not ok and isinstance(out, ValueError)
        return
    check_result("options", problem, solver.solve(), limits, options)


@fuzz(40)
@given(
    st.one_of(st.integers(61, 2**31 - 1), st.sampled_from([10**8, 2**31 - 1])),
    st.one_of(st.integers(1, 2**31 - 1), st.sampled_from([1, 2, MAX_THREADS, MAX_THREADS + 1, 5000])),
    st.integers(0, 2),
)
def test_large_iteration_and_thread_counts(max_iterations, threads, constraints):
    """Any max_iterations up to 2^31 - 1 is a valid limit (the history grows with the iterations taken, not
    with the limit); threads beyond SolverOptions.max_threads is a ValueError saying so. The other options are
    the defaults, under which the problem converges in a few iterations."""
    options = kido.SolverOptions()
    options.max_iterations, options.threads = max_iterations, threads
    problem = base_problem(N=3)
    for _ in range(constraints):
        problem.add_running_constraint(
            kido.TorqueLimits(ROBOT, lower=-np.full(NV, 20.0), upper=np.full(NV, 20.0))
        )
    ok, solver = attempt("Solver", kido.Solver, problem, options)
    assert ok == (threads <= MAX_THREADS), (threads, solver)
    if not ok:
        assert "threads" in str(solver) and str(MAX_THREADS) in str(solver), solver
        return
    result = solver.solve()
    check_result("large counts", problem, result, options=options)
    assert result.converged and result.iterations < 100, (result.status, result.iterations)
    assert len(result.history["kkt_error"]) == result.iterations + 1


# ---------------------------------------------------------------------------------------------------------------
# 6. Random problems: costs, constraint combinations, horizons, initial states, options


WEIGHTS = st.one_of(st.sampled_from([0.0, 1e-300, 1e-8, 1e-3, 1.0, 1e3, 1e300]), st.floats(0, 100))


@st.composite
def bounds(draw, kind):
    """Random bounds: each entry finite or infinite on either side, lower > upper sometimes (infeasible)."""
    entries = st.one_of(st.floats(-20, 20), st.sampled_from([0.0, 1e-300, 1e300, -1e300]))
    lower = np.array([draw(st.one_of(entries, st.just(-math.inf))) for _ in range(NV)])
    upper = np.array([draw(st.one_of(entries, st.just(math.inf))) for _ in range(NV)])
    if draw(st.booleans()):  # mostly lower <= upper
        lower, upper = np.minimum(lower, upper), np.maximum(lower, upper)
    return lower, upper


@st.composite
def problems(draw):
    """A random problem on the 2-link arm, with the limits it holds: (problem, limits, options)."""
    N = draw(st.integers(1, 8), label="N")
    T = draw(
        st.one_of(st.sampled_from([1e-10, 1e-8, 1e-3, 0.3, 1.0, 10.0, 1e6]), st.floats(0.01, 5)), label="T"
    )
    state = st.one_of(SMALL_FLOATS, st.sampled_from([10.0, -10.0, 1e6]))
    q0 = np.array(draw(st.tuples(state, state), label="q0"))
    v0 = np.array(draw(st.tuples(state, state), label="v0"))
    problem = kido.Problem(ROBOT, T, N)
    problem.set_initial_state(q0, v0)
    costs = draw(
        st.lists(st.sampled_from(["q", "v", "a", "u", "tip", "placement", "com", "qN", "vN"]), max_size=6)
    )
    for cost in costs:
        w = draw(WEIGHTS, label=f"weight {cost}")
        ref = np.array(draw(st.tuples(*[SMALL_FLOATS] * 6)))
        make = {
            "q": lambda: kido.ConfigurationCost(ROBOT, w, ref[:NQ]),
            "qN": lambda: kido.ConfigurationCost(ROBOT, w, ref[:NQ]),
            "v": lambda: kido.VelocityCost(ROBOT, w, ref[:NV]),
            "vN": lambda: kido.VelocityCost(ROBOT, w, ref[:NV]),
            "a": lambda: kido.AccelerationCost(ROBOT, w, ref[:NV]),
            "u": lambda: kido.TorqueCost(ROBOT, w, ref[:NV]),
            "tip": lambda: kido.FramePositionCost(ROBOT, "tip", w, ref[:3]),
            "placement": lambda: kido.FramePlacementCost(ROBOT, "tip", w, np.eye(4)),
            "com": lambda: kido.CenterOfMassCost(ROBOT, w, ref[:3]),
        }[cost]
        if cost.endswith("N") or (cost not in "au" and draw(st.booleans())):
            problem.add_terminal_cost(make())
        else:
            problem.add_running_cost(make(), stage=draw(st.none() | st.integers(0, N - 1)))
    limits = []
    for k in range(draw(st.integers(0, 4), label="constraints")):
        kind = draw(
            st.sampled_from(["torque", "velocity", "position", "acceleration", "affine"]), label=f"c{k}"
        )
        if kind == "affine":
            cols = draw(st.sampled_from([2 * NV, 4 * NV]))
            C = draw(hnp.arrays(np.float64, (draw(st.integers(1, 2)), cols), elements=st.floats(-1, 1)))
            d = draw(hnp.arrays(np.float64, C.shape[0], elements=st.floats(-5, 5)))
            first, second = C, d
            ok, constraint = attempt("AffineInequality", kido.AffineInequality, ROBOT, C, d)
        else:
            first, second = draw(bounds(kind), label=f"bounds{k}")
            ok, constraint = attempt(
                kind, BOXES[kind.capitalize() + "Limits"], ROBOT, lower=first, upper=second
            )
            assert ok == bool((first <= second).all()), (first, second, constraint)
            if not ok:
                assert "infeasible bounds" in str(constraint)
                continue
        where = draw(st.sampled_from(["running", "stage", "terminal"]), label=f"where{k}")
        if where == "terminal" and kind == "affine" and draw(st.booleans(), label=f"zero a, u columns {k}"):
            # C over (q, v, a, u) with zero a and u columns: still not a terminal constraint (by its shape)
            first = np.hstack([first[:, : 2 * NV], np.zeros((first.shape[0], first.shape[1] - 2 * NV))])
            constraint = kido.AffineInequality(ROBOT, first, second)
        terminal_ok = kind in ("velocity", "position") or (kind == "affine" and first.shape[1] == 2 * NV)
        if where == "running":
            problem.add_running_constraint(constraint)
            stages = range(N)
        elif where == "stage":
            stage = draw(st.integers(-1, N), label=f"stage{k}")
            ok, out = attempt(
                "add_running_constraint", problem.add_running_constraint, constraint, stage=stage
            )
            assert ok == (0 <= stage < N), out
            stages = [stage] if ok else []
        else:
            ok, out = attempt("add_terminal_constraint", problem.add_terminal_constraint, constraint)
            assert ok == terminal_ok, (kind, out)
            stages = [N] if ok else []
        limits.append((kind, stages, first, second))
    options = kido.SolverOptions()
    options.max_iterations = draw(st.integers(0, 60), label="max_iterations")
    # kkt_tolerance <= 1e-8: the limits then hold to 1e-8 (check_result); looser ones in test_solver_options.
    options.kkt_tolerance = draw(st.sampled_from([1e-8, 1e-10, 3e-9]), label="kkt_tolerance")
    options.threads = draw(st.sampled_from([1, 1, 2]), label="threads")
    options.line_search = draw(st.booleans(), label="line_search")
    options.exact_hessian = draw(st.booleans(), label="exact_hessian")
    options.switch_to_exact_hessian = draw(st.booleans(), label="switch")
    options.barrier_update = draw(st.sampled_from(["monotone", "fixed"]), label="barrier_update")
    options.line_search_method = draw(st.sampled_from(["merit", "filter"]), label="line_search_method")
    options.barrier_init = draw(st.sampled_from([0.1, 1e-3, 1.0, 1e-8]), label="barrier_init")
    return problem, limits, options


@fuzz(80)
@given(problems())
def test_random_problems(case):
    """Random costs, weights (0 to 1e300), horizons (1e-10 s to 1e6 s), initial states (outside the URDF limits,
    huge), subsets of limits with random bounds (infinite entries, lower > upper rejected, per stage, terminal)
    and options: solve() never raises, and a converged result is finite, dynamically consistent and within
    every limit; twice in a row (the warm start) too."""
    problem, limits, options = case
    solver = kido.Solver(problem, options)
    for attempt_number in range(2):
        result = solver.solve()
        what = f"solve #{attempt_number} (T = {problem.T}, N = {problem.N}, q0 = {problem.q0}, v0 = {problem.v0})"
        check_result(what, problem, result, limits, options)
    log("kkt_error at the result", solver.kkt_error())


# ---------------------------------------------------------------------------------------------------------------
# 7. Contacts (on the Panda: a point contact at the hand is well posed there)


def add_foreign_force_cost(problem, declared, data):
    """A ContactForceCost built on another problem whose contacts are random: `problem` accepts it iff its own
    contact of that index is on the same frame with the same dimension."""
    other = kido.Problem(PANDA, 0.2, problem.N)
    frames = data.draw(
        st.lists(
            st.sampled_from(["panda_hand", "panda_link5", "panda_link3"]), min_size=1, max_size=3, unique=True
        ),
        label="other problem's contacts",
    )
    kinds = [data.draw(st.sampled_from(["point", "surface"]), label=f"other {f}") for f in frames]
    for frame, kind in zip(frames, kinds):
        other.add_contact(frame, kind, q=PANDA_Q)
    k = data.draw(st.integers(0, len(frames) - 1), label="other contact")
    dim = 3 if kinds[k] == "point" else 6
    cost = kido.ContactForceCost(other, frames[k], 1e-3, np.zeros(dim))
    ok, out = attempt("add foreign ContactForceCost", problem.add_running_cost, cost)
    mine = list(declared.items())
    matches = k < len(mine) and mine[k][0] == frames[k] and (3 if mine[k][1] == "point" else 6) == dim
    assert ok == matches, (frames, kinds, k, mine, out)
    if not ok:
        assert isinstance(out, ValueError) and frames[k] in str(out), out


@fuzz(100)
@given(st.data())
def test_contacts(data):
    """Random contact declarations (frames, types, references), friction, centre-of-pressure limits, Baumgarte
    gains, contact schedules and force costs on the Panda: each call succeeds or raises ValueError/TypeError,
    and a converged solve holds the friction cones it was given. The Solver is built before or after the
    contacts are declared, and force costs of another problem are accepted only for a contact of this one."""
    N = data.draw(st.integers(1, 4), label="N")
    problem = kido.Problem(PANDA, 0.2, N)
    problem.set_initial_state(PANDA_Q, np.zeros(PANDA.nv))
    problem.add_running_cost(kido.ConfigurationCost(PANDA, 1.0, PANDA_Q + 0.2))
    problem.add_running_cost(kido.TorqueCost(PANDA, 1e-3))
    problem.add_running_cost(kido.AccelerationCost(PANDA, 1e-4))
    options = kido.SolverOptions()
    options.max_iterations = 40
    early = data.draw(st.sampled_from([None, "built", "solved"]), label="solver before the contacts")
    if early:
        solver = kido.Solver(problem, options)
        if early == "solved":
            check_result("before the contacts", problem, solver.solve(), options=options)
    frames = ["panda_hand", "panda_link5", "panda_link3", "universe", "no_such_frame"]
    declared, friction = {}, {}
    for k in range(data.draw(st.integers(0, 3), label="contacts")):
        frame = data.draw(st.sampled_from(frames), label=f"frame{k}")
        kind = data.draw(st.sampled_from(["point", "surface", "point3d", "line"]), label=f"type{k}")
        by_q = data.draw(st.booleans(), label=f"by q {k}")
        if by_q:
            q = data.draw(st.one_of(st.just(PANDA_Q), vector_arguments(PANDA.nq)), label=f"q{k}")
            ok, out = attempt("add_contact(q)", problem.add_contact, frame, kind, q=q)
        else:
            reference = data.draw(st.one_of(placements(), vector_arguments(3)), label=f"reference{k}")
            ok, out = attempt("add_contact(reference)", problem.add_contact, frame, kind, reference=reference)
        if frame not in PANDA.frame_names or kind == "line" or frame in declared:
            assert not ok, (frame, kind)
        if ok:
            assert out == len(declared)
            declared[frame] = "point" if kind.startswith("point") else "surface"
    for frame in list(declared) + ["no_such_frame"]:
        if data.draw(st.booleans(), label=f"friction on {frame}"):
            mu = data.draw(st.one_of(FLOATS, st.floats(0.1, 2)), label=f"mu {frame}")
            ok, out = attempt("set_friction_coefficient", problem.set_friction_coefficient, frame, mu)
            assert ok == (frame in declared and math.isfinite(mu) and mu > 0), (frame, mu, out)
            if ok:
                friction[frame] = mu
        if data.draw(st.booleans(), label=f"cop on {frame}"):
            x, y = data.draw(st.tuples(FLOATS, FLOATS), label=f"cop {frame}")
            ok, out = attempt(
                "set_center_of_pressure_limits", problem.set_center_of_pressure_limits, frame, x, y
            )
            if ok:
                assert declared.get(frame) == "surface" and frame in friction and x >= 0 and y >= 0
    if data.draw(st.booleans(), label="gains"):
        kp, kv = data.draw(st.tuples(FLOATS, FLOATS), label="kp, kv")
        ok, _ = attempt("set_baumgarte_gains", problem.set_baumgarte_gains, kp, kv)
        assert ok == (math.isfinite(kp) and math.isfinite(kv) and kp >= 0 and kv >= 0)
    elif data.draw(st.booleans(), label="time constant"):
        tc = data.draw(FLOATS, label="tc")
        ok, _ = attempt("set_baumgarte_time_constant", problem.set_baumgarte_time_constant, tc)
        if ok:
            assert math.isfinite(tc) and tc > 0
            assert all(math.isfinite(g) for g in problem.baumgarte_gains), (tc, problem.baumgarte_gains)
    for i in data.draw(st.lists(st.integers(0, N - 1), max_size=2), label="scheduled stages"):
        status = data.draw(st.lists(st.booleans(), max_size=4), label=f"status {i}")
        ok, _ = attempt("set_contact_status", problem.set_contact_status, i, status)
        assert ok == (len(status) == len(declared))
    for frame in declared:
        if data.draw(st.booleans(), label=f"force cost {frame}"):
            dim = 3 if declared[frame] == "point" else 6
            ok, cost = attempt(
                "ContactForceCost",
                kido.ContactForceCost,
                problem,
                frame,
                data.draw(WEIGHTS),
                data.draw(vector_arguments(dim, elements=FINITE, dtypes=[np.float64])),
            )
            if ok:
                problem.add_running_cost(cost)
    if data.draw(st.booleans(), label="force cost of another problem"):
        add_foreign_force_cost(problem, declared, data)
    if early:
        ok, result = attempt("solve", solver.solve)
    else:
        ok, solver = attempt("Solver", kido.Solver, problem, options)
        result = solver.solve() if ok else solver
    # A contact on a frame fixed to the universe is rejected here (or by solve()), not by add_contact.
    if not ok:
        assert "universe" in declared and "universe" in str(result), result
        return
    check_result("contacts", problem, result, options=options)
    if result.converged:
        for i in range(N):
            assert result.f[i].shape == (problem.num_forces(i),) and np.isfinite(result.f[i]).all()
            offset = 0
            for frame, active in zip(problem.contact_frames, problem.contact_status(i)):
                if not active:
                    continue
                dim = 3 if declared[frame] == "point" else 6
                f = result.f[i][offset : offset + dim]
                offset += dim
                if frame in friction:
                    R = problem.contact_reference(frame)[:3, :3] if dim == 3 else np.eye(3)
                    fs = R.T @ f[:3]
                    bound = friction[frame] / math.sqrt(2) * fs[2]
                    tol = 1e-8 * max(1.0, abs(fs[2]))
                    assert fs[2] >= -tol and abs(fs[0]) <= bound + tol and abs(fs[1]) <= bound + tol, (
                        frame,
                        fs,
                    )


# ---------------------------------------------------------------------------------------------------------------
# 8. Sequences of calls on one problem and its solver (structure changes between solves, warm starts)


class ProblemAndSolver(RuleBasedStateMachine):
    """Interleaves problem edits (costs, constraints, bounds, references, initial state), solver calls (solve,
    reset, kkt_error, set_initial_guess, options) in random orders, contacts declared (and scheduled) before or
    after the solver is built; after every solve the result properties. Every step is logged (KIDO_FUZZ_LOG) as
    the Python line that replays it."""

    def replay(self, line):
        log(f"#replay {line}")

    @initialize(N=st.integers(1, 6), contact=st.booleans())
    def build(self, N, contact):
        self.replay(f"problem = base_problem(N={N})")
        self.problem = base_problem(N=N)
        if contact:
            kind = "surface" if N % 2 else "point"
            self.replay(f"problem.add_contact('tip', '{kind}', q=np.zeros(NQ))")
            self.problem.add_contact("tip", kind, q=np.zeros(NQ))
        self.options = kido.SolverOptions()
        self.options.max_iterations = 30
        self.replay("options = kido.SolverOptions(); options.max_iterations = 30")
        self.replay("solver = kido.Solver(problem, options)")
        self.solver = kido.Solver(self.problem, self.options)
        self.limits = []
        self.boxes = []

    @rule(
        kind=st.sampled_from(["torque", "velocity", "position"]),
        u=st.floats(0.1, 30),
        stage=st.none() | st.integers(0, 5),
    )
    def add_limits(self, kind, u, stage):
        box = BOXES[kind.capitalize() + "Limits"](ROBOT, lower=-np.full(NV, u), upper=np.full(NV, u))
        stage = None if stage is None or stage >= self.problem.N else stage
        self.replay(
            f"box{len(self.boxes)} = kido.{kind.capitalize()}Limits(ROBOT, lower=-np.full(NV, {u!r}), upper=np.full(NV, {u!r}))"
        )
        self.replay(f"problem.add_running_constraint(box{len(self.boxes)}, stage={stage})")
        self.problem.add_running_constraint(box, stage=stage)
        self.limits.append((kind, range(self.problem.N) if stage is None else [stage], box))
        self.boxes.append(box)

    @rule(data=st.data())
    def change_bounds(self, data):
        if self.boxes:
            k = data.draw(st.integers(0, len(self.boxes) - 1))
            u = data.draw(st.floats(0.1, 30))
            self.replay(f"box{k}.set_bounds(-np.full(NV, {u!r}), np.full(NV, {u!r}))")
            self.boxes[k].set_bounds(-np.full(NV, u), np.full(NV, u))

    @rule(w=WEIGHTS, kind=st.sampled_from(["a", "u", "v"]), terminal=st.booleans())
    def add_cost(self, w, kind, terminal):
        cost = {"a": kido.AccelerationCost, "u": kido.TorqueCost, "v": kido.VelocityCost}[kind](ROBOT, w)
        where = "terminal" if terminal else "running"
        self.replay(f"problem.add_{where}_cost(kido.{type(cost).__name__}(ROBOT, {w!r}))  # may raise")
        ok, _ = attempt(
            "add cost", self.problem.add_terminal_cost if terminal else self.problem.add_running_cost, cost
        )
        assert ok == (not terminal or kind == "v")

    @rule()
    def clear_costs(self):
        self.replay("problem.clear_costs()")
        self.problem.clear_costs()

    @rule()
    def clear_constraints(self):
        self.replay("problem.clear_constraints()")
        self.problem.clear_constraints()
        self.limits, self.boxes = [], []

    @rule(q0=st.tuples(SMALL_FLOATS, SMALL_FLOATS), v0=st.tuples(SMALL_FLOATS, SMALL_FLOATS))
    def set_initial_state(self, q0, v0):
        self.replay(f"problem.set_initial_state(np.array({q0!r}), np.array({v0!r}))")
        self.problem.set_initial_state(np.array(q0), np.array(v0))

    @rule(value=st.floats(-3, 3), which=st.sampled_from(["q", "v", "a", "u"]))
    def set_initial_guess(self, value, which):
        rows = self.problem.N + (1 if which in "qv" else 0)
        self.replay(f"solver.set_initial_guess({which}=np.full(({rows}, NV), {value!r}))")
        self.solver.set_initial_guess(**{which: np.full((rows, NV), value)})

    @rule(data=st.data())
    def set_contact_status(self, data):
        if self.problem.contact_frames:
            stage, active = data.draw(st.integers(0, self.problem.N - 1)), data.draw(st.booleans())
            self.replay(f"problem.set_contact_status({stage}, [{active}])")
            self.problem.set_contact_status(stage, [active])

    @rule(kind=st.sampled_from(["point", "surface"]))
    def add_contact(self, kind):
        if self.problem.contact_frames:
            return  # the arm has one frame a contact can hold
        self.replay(f"problem.add_contact('tip', '{kind}', q=np.zeros(NQ))")
        self.problem.add_contact("tip", kind, q=np.zeros(NQ))

    @rule()
    def reset(self):
        self.replay("solver.reset()")
        self.solver.reset()

    @rule()
    def kkt_error(self):
        self.replay("solver.kkt_error()")
        ok, value = attempt("kkt_error", self.solver.kkt_error)
        assert ok and (value >= 0 or math.isnan(value)), value

    @rule(
        line_search=st.booleans(),
        exact=st.booleans(),
        barrier=st.sampled_from(["monotone", "fixed"]),
        method=st.sampled_from(["merit", "filter"]),
    )
    def change_options(self, line_search, exact, barrier, method):
        self.replay(f"solver.options.line_search, solver.options.exact_hessian = {line_search}, {exact}")
        self.replay(
            f"solver.options.barrier_update, solver.options.line_search_method = '{barrier}', '{method}'"
        )
        options = self.solver.options
        options.line_search, options.exact_hessian = line_search, exact
        options.barrier_update, options.line_search_method = barrier, method

    @rule()
    def solve(self):
        self.replay("solver.solve()")
        limits = [(kind, stages, box.lower, box.upper) for kind, stages, box in self.limits]
        check_result("state machine", self.problem, self.solver.solve(), limits, self.solver.options)


TestProblemAndSolver = ProblemAndSolver.TestCase
TestProblemAndSolver.settings = fuzz(40, stateful_step_count=12)


# ---------------------------------------------------------------------------------------------------------------
# Regression tests: one minimal reproducer per bug the fuzzing found (those that crashed run in a subprocess)

PRELUDE = """
import numpy as np
import kido
robot = kido.Robot.from_urdf_string({urdf!r})

def rejects(call, *words):
    try:
        call()
    except ValueError as e:
        assert all(w in str(e) for w in words), (words, str(e))
    else:
        raise AssertionError("accepted")
"""


def run_isolated(code, timeout=60, env=None):
    """Runs the reproducer in a fresh interpreter limited to 4 GiB of address space; passes iff it ends normally
    (a ValueError/TypeError counts as normal: the script catches them) within the timeout."""
    script = PRELUDE.format(urdf=TWO_LINK_URDF) + "try:\n" + textwrap.indent(textwrap.dedent(code), "    ")
    script += "\nexcept (ValueError, TypeError) as e:\n    assert str(e).strip()\nprint('finished')\n"

    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))
        os.nice(5)

    try:
        proc = subprocess.run(
            [sys.executable, "-c", script],
            capture_output=True,
            text=True,
            timeout=timeout,
            preexec_fn=limit,
            env=None if env is None else {**os.environ, **env},
        )
    except subprocess.TimeoutExpired:
        pytest.fail(f"hangs (> {timeout} s)")
    assert proc.returncode == 0 and "finished" in proc.stdout, (proc.returncode, proc.stderr[-2000:])


def test_num_inequalities_out_of_range():
    """Regression test; the bug was: Problem.num_inequalities(stage) does not check stage: segfault."""
    run_isolated("rejects(lambda: kido.Problem(robot, 1.0, 3).num_inequalities(10**9), 'stage', '[0, 3]')")


def test_num_forces_negative_stage():
    """Regression test; the bug was: Problem.num_forces(stage) does not check stage < 0: segfault."""
    run_isolated("rejects(lambda: kido.Problem(robot, 1.0, 3).num_forces(-(10**9)), 'stage', '[0, 3]')")


def test_num_equalities_negative_stage():
    """Regression test; the bug was: Problem.num_equalities(stage) does not check stage < 0: segfault."""
    run_isolated("rejects(lambda: kido.Problem(robot, 1.0, 3).num_equalities(-1), 'stage', '[0, 3]')")


def test_contact_force_cost_of_another_problem():
    """Regression test; the bug was: ContactForceCost is not checked against the problem it is added to: a 6-D
    force cost (surface contact of another problem) on a problem whose contact on that frame is a 3-D
    point: segfault in solve()."""
    run_isolated(
        """
        other = kido.Problem(robot, 1.0, 3)
        other.add_contact("tip", "surface", q=np.zeros(2))
        problem = kido.Problem(robot, 1.0, 3)
        problem.add_contact("tip", "point", q=np.zeros(2))
        rejects(lambda: problem.add_running_cost(kido.ContactForceCost(other, "tip", 1.0, np.zeros(6))), "tip")
        kido.Solver(problem).solve()
        """
    )


def test_upper_shorter_than_lower():
    """Regression test; the bug was: BoxConstraint's constructor counts the finite bounds (countFinite, in the
    Inequality initialiser) over lower.size() entries of both vectors before checkBounds compares the
    sizes: an upper bound shorter than the lower one is read out of bounds (empty: segfault); every box
    (Torque/Velocity/Position/AccelerationLimits)."""
    run_isolated("rejects(lambda: kido.TorqueLimits(robot, lower=np.zeros(2), upper=np.zeros(0)), 'size')")


def test_terminal_affine_inequality_over_controls():
    """Regression test; the bug was: AffineInequality with C of shape (m, 4 nv) whose a, u columns are zero
    passes Problem's terminal check (dependsOnControls looks at the entries), and at the terminal stage its
    gradient/Gramian (C.cols() = 4 nv) are added into the 2 nv-sized terminal blocks: heap overrun,
    segfault in solve() (m >= 2; m = 1 silently)."""
    run_isolated(
        """
        problem = kido.Problem(robot, 1.0, 1)
        C = np.zeros((3, 8))
        rejects(lambda: problem.add_terminal_constraint(kido.AffineInequality(robot, C, np.ones(3))), "terminal")
        kido.Solver(problem).solve()
        """
    )


def test_reset_after_new_constraints():
    """Regression test; the bug was: Solver.reset() (initializeFromInitialState) initialises the slacks of the
    problem's present constraints in the stage workspaces of the structure the solver last saw (no
    rebuildIfProblemChanged): segfault after a constraint was added since the last solve()/kkt_error()."""
    run_isolated(
        """
        problem = kido.Problem(robot, 1.0, 1)
        problem.add_running_constraint(kido.TorqueLimits(robot))
        solver = kido.Solver(problem)
        problem.add_running_constraint(kido.TorqueLimits(robot))
        solver.reset()
        assert [s.size for s in solver.solve().s] == [problem.num_inequalities(i) for i in range(2)]
        """
    )


def test_huge_thread_count_is_rejected():
    """Regression test; the bug was: SolverOptions.threads has no upper bound: 5000 threads end the process in
    libgomp ('Thread creation failed') under a 4 GiB address-space limit (10**6: MemoryError after 10 s
    allocating one Data per thread); a maximum (e.g. the number of cores or stages) or a clamp is the fix."""
    run_isolated(
        """
        problem = kido.Problem(robot, 1.0, 3)
        problem.add_running_cost(kido.TorqueCost(robot, 1.0))
        options = kido.SolverOptions()
        options.threads = 5000
        rejects(lambda: kido.Solver(problem, options), "threads", str(kido.SolverOptions.max_threads))
        """,
        env={
            "OMP_STACKSIZE": "64M"
        },  # 5000 thread stacks cannot fit in 4 GiB, whatever the default stack size
    )


def test_huge_horizon_is_rejected():
    """Regression test; the bug was: Problem(robot, T, N) has no upper bound on N: N = 10**9 raises
    MemoryError (std::bad_alloc) under a memory limit, and meets the OOM killer without one; a ValueError
    naming a maximum N is the contract."""
    run_isolated("rejects(lambda: kido.Problem(robot, 1.0, 10**9), 'N must', str(kido.Problem.max_stages))")


def test_extreme_time_steps():
    """Regression test; the bug was: Problem(robot, T, N) computed its default Baumgarte gains from the time
    constant 4 T / N, which overflows for T = 1.7e308 (ValueError about a Baumgarte time constant the caller
    never set), while 1 / (4 Δτ)² overflowed to k_p = inf for Δτ < 1e-154 (and for a tiny
    set_baumgarte_time_constant): infinite gains, silently."""
    huge = kido.Problem(ROBOT, 1.7e308, 1)
    assert huge.dt == 1.7e308 and all(math.isfinite(g) for g in huge.baumgarte_gains)
    with pytest.raises(ValueError, match="time step"):
        kido.Problem(ROBOT, 1e-160, 1)
    tiny = kido.Problem(ROBOT, kido.Problem.min_time_step, 1)
    assert all(math.isfinite(g) for g in tiny.baumgarte_gains)
    with pytest.raises(ValueError, match="too small"):
        tiny.set_baumgarte_time_constant(1e-160)


def test_initial_guess_after_a_contact_schedule_change():
    """Regression test; the bug was: Solver.set_initial_guess(q=...) copies the solver's contact forces f and
    multipliers mu into the guess, so after problem.set_contact_status changed a stage's contacts it raised
    ValueError('initial guess: f[1] / mu[1] must have sizes 0 / 0') about arguments the caller cannot give."""
    problem = contact_problem()
    solver = kido.Solver(problem)
    assert solver.solve().f[1].shape == (3,)
    problem.set_contact_status(1, [False])
    solver.set_initial_guess(q=np.zeros((problem.N + 1, NQ)))
    result = solver.solve()
    assert [f.shape for f in result.f] == [(3,), (0,), (3,)]


def test_huge_int_weight():
    """Regression test; the bug was: toWeight: a Python int beyond double range raises
    RuntimeError('std::bad_cast')."""
    with pytest.raises(ValueError, match="weight"):
        kido.TorqueCost(ROBOT, 10**400)


def test_num_running_costs_out_of_range():
    """Regression test; the bug was: Problem.num_running_costs(stage) raises IndexError (add_running_cost:
    ValueError)."""
    with pytest.raises(ValueError, match=r"stage 3 out of range \[0, 2\]"):
        base_problem().num_running_costs(3)


def test_contact_status_out_of_range():
    """Regression test; the bug was: Problem.contact_status(stage) raises IndexError (set_contact_status:
    ValueError)."""
    with pytest.raises(ValueError, match=r"stage 3.*0\.\.2"):
        contact_problem().contact_status(3)


def test_contact_set_index_out_of_range():
    """Regression test; the bug was: ContactSet.set_reference_position(k, p) raises IndexError for a bad k."""
    contacts = kido.ContactSet(ROBOT, [("tip", kido.ContactType.Point3D)])
    with pytest.raises(ValueError, match=r"contact index 1 out of range \[0, 0\]"):
        contacts.set_reference_position(1, np.zeros(3))


def test_normalize_rejects_nan():
    """Regression test; the bug was: Robot.normalize(q) checks only the size: NaN in, NaN out."""
    with pytest.raises(ValueError, match="NaN"):
        ROBOT.normalize(np.full(NQ, np.nan))


def test_contact_set_reference_position_rejects_nan():
    """Regression test; the bug was: ContactSet.set_reference_position(k, p) accepts NaN (contact_residual:
    NaN)."""
    contacts = kido.ContactSet(ROBOT, [("tip", kido.ContactType.Point3D)])
    with pytest.raises(ValueError, match="NaN"):
        contacts.set_reference_position(0, np.full(3, np.nan))


def test_contact_set_reference_placement_is_checked():
    """Regression test; the bug was: ContactSet.set_reference_placement(k, M) checks neither finiteness nor
    the rotation block (Problem.set_contact_reference does, through toPlacement)."""
    contacts = kido.ContactSet(ROBOT, [("tip", kido.ContactType.Point3D)])
    with pytest.raises(ValueError, match="rotation"):
        contacts.set_reference_placement(0, np.full((4, 4), 3.0))
    with pytest.raises(ValueError, match="NaN"):
        contacts.set_reference_placement(0, np.full((4, 4), np.nan))


def test_contact_residual_rejects_nan_gains():
    """Regression test; the bug was: contact_residual(..., k_p, k_v) accepts NaN gains (returns NaN)."""
    contacts = kido.ContactSet(ROBOT, [("tip", kido.ContactType.Point3D)])
    z = np.zeros(NV)
    with pytest.raises(ValueError, match="gains"):
        kido.contact_residual(ROBOT, contacts, z, z, z, math.nan, 1.0)
    with pytest.raises(ValueError, match="gains"):
        kido.contact_residual_derivatives(ROBOT, contacts, z, z, z, 1.0, -math.inf)


def test_contact_added_after_the_solver_is_built():
    """Regression test; the bug was: Solver decides its contact path in the constructor only: a contact
    declared afterwards is ignored (solve() reports converged in 0 iterations with no forces; the hand is
    0.13 m off the contact)."""
    problem = base_problem(robot=PANDA, N=4, T=0.2, q0=PANDA_Q)
    solver = kido.Solver(problem)
    assert solver.solve().converged
    problem.add_contact("panda_hand", "point", q=PANDA_Q)
    result = solver.solve()
    assert result.converged and all(f.shape == (3,) for f in result.f), result.reason
    # The contact's equalities (5) hold at every stage (the hand drifts by the Euler discretisation only),
    # and the warm start from the contact-free solution ends where a solver built with the contact does.
    contacts = kido.ContactSet(PANDA, [("panda_hand", kido.ContactType.Point3D)])
    contacts.set_reference_position(0, PANDA.frame_placement(PANDA_Q, "panda_hand")[:3, 3])
    kp, kv = problem.baumgarte_gains
    for q, v, a in zip(result.q, result.v, result.a):
        np.testing.assert_allclose(kido.contact_residual(PANDA, contacts, q, v, a, kp, kv), 0, atol=1e-7)
    fresh = kido.Solver(problem).solve()
    assert fresh.converged
    np.testing.assert_allclose(result.q, fresh.q, atol=1e-6)
    np.testing.assert_allclose(np.concatenate(result.f), np.concatenate(fresh.f), rtol=1e-6, atol=1e-5)


def test_contact_force_cost_needs_its_contact():
    """Regression test; the bug was: ContactForceCost of another problem is accepted by a problem without that
    contact (silently no cost)."""
    with pytest.raises(ValueError, match="does not declare"):
        base_problem().add_running_cost(kido.ContactForceCost(contact_problem(), "tip", 1.0, np.zeros(3)))


def test_tiny_time_step_converges_off_the_constraints():
    """Regression test; the bug was: The KKT error scales the inverse dynamics (2) and the inequalities (7) by
    Δτ: with Δτ = 1e-8 solve() reports converged after 1 iteration with a torque limit violated by 0.05 and
    u off ID(q, v, a) by 0.04 (Δτ = 1e-10: at iteration 0, violated by 10); the primal residuals need an
    unscaled test."""
    problem = kido.Problem(ROBOT, 1e-8, 1)
    problem.set_initial_state(np.array([1.0, 0.5]), np.zeros(NV))
    problem.add_running_cost(kido.TorqueCost(ROBOT, 1.0))
    problem.add_running_constraint(kido.TorqueLimits(ROBOT, lower=np.full(NV, 10.0), upper=np.full(NV, 20.0)))
    result = kido.Solver(problem).solve()
    assert result.converged, result.reason
    assert result.max_violation <= 1e-8 and np.all(result.u[0] >= 10 - 1e-8), result.u
    np.testing.assert_allclose(result.u[0], ROBOT.rnea(result.q[0], result.v[0], result.a[0]), atol=1e-8)


def test_rejected_friction_coefficient_leaves_the_old_one():
    """Regression test; the bug was: Problem.set_friction_coefficient stores the coefficient before
    ContactWrenchCone validates it: after a rejected value the cone keeps the old one, but
    set_center_of_pressure_limits reads the rejected one and fails."""
    problem = base_problem()
    problem.add_contact("tip", "surface", q=np.zeros(NQ))
    problem.set_friction_coefficient("tip", 1.0)
    with pytest.raises(ValueError, match="friction"):
        problem.set_friction_coefficient("tip", -1.0)
    problem.set_center_of_pressure_limits(
        "tip", 0.1, 0.1
    )  # ValueError: "set the friction coefficient ... before"


@pytest.mark.parametrize(
    "call",
    [
        lambda: kido.TorqueCost(ROBOT, 1.0, np.zeros(0)),
        lambda: kido.VelocityCost(ROBOT, 1.0, np.zeros(0)),
        lambda: kido.AccelerationCost(ROBOT, 1.0, np.zeros(0)),
        lambda: ROBOT.with_locked_joints(["joint2"], np.zeros(0)),
        lambda: kido.Robot.from_urdf_string(TWO_LINK_URDF, ["joint2"], np.zeros(0)),
    ],
    ids=["TorqueCost", "VelocityCost", "AccelerationCost", "with_locked_joints", "from_urdf_string"],
)
def test_empty_array_is_not_a_default(call):
    """Regression test; the bug was: An optional vector argument given as an empty array is taken as 'not
    given' (optionalVector): no size error, the default is used."""
    with pytest.raises(ValueError, match="size"):
        call()


@pytest.mark.parametrize("function", ["contact_inverse_dynamics", "contact_inverse_dynamics_derivatives"])
def test_contact_inverse_dynamics_rejects_nan_forces(function):
    """Regression test; the bug was: contact_inverse_dynamics(_derivatives) check f's size, not its values:
    NaN in, NaN out."""
    contacts = kido.ContactSet(ROBOT, [("tip", kido.ContactType.Point3D)])
    z = np.zeros(NV)
    with pytest.raises(ValueError, match="NaN"):
        getattr(kido, function)(ROBOT, contacts, z, z, z, np.full(3, np.nan))


def test_cost_of_another_robot_is_rejected():
    """Regression test; the bug was: Problem.add_*_cost checks a cost's robot by its nv only: a
    FramePositionCost for 'tip' built on another 2-DOF arm is accepted by a robot without a 'tip' frame and
    tracks whatever frame has its index (here 'sensor'); with another nq (continuous joints) or fewer
    frames the solve raises pinocchio's internal ValueError instead."""
    other = kido.Robot.from_urdf_string(TWO_LINK_URDF.replace('"tip', '"sensor'))
    assert "tip" not in other.frame_names
    problem = base_problem(robot=other)
    with pytest.raises(ValueError, match="joints or frames differ"):
        problem.add_terminal_cost(kido.FramePositionCost(ROBOT, "tip", 1.0, np.zeros(3)))
    with pytest.raises(ValueError, match="joints or frames differ"):
        problem.add_running_cost(kido.ConfigurationCost(ROBOT, 1.0, Q_REF))
    # The same model loaded again is the same robot.
    same = base_problem(robot=kido.Robot.from_urdf_string(TWO_LINK_URDF))
    same.add_terminal_cost(kido.FramePositionCost(ROBOT, "tip", 1.0, np.zeros(3)))
    assert same.num_terminal_costs == 2


def test_max_iterations_int_max():
    """Regression test; the bug was: Solver::solve reserves the history with max_iterations + 1 in int
    arithmetic: max_iterations = 2**31 - 1 (accepted by SolverOptions::check) overflows,
    ValueError('vector::reserve'), a message that names no option."""
    options = kido.SolverOptions()
    options.max_iterations = 2**31 - 1
    assert kido.Solver(base_problem(), options).solve().converged


def test_large_max_iterations():
    """Regression test; the bug was: Solver::solve reserves max_iterations + 1 history rows up front:
    max_iterations = 10**8 (a problem that converges in 2 iterations) raises MemoryError under a 4 GiB
    limit (~10 GB without one)."""
    run_isolated(
        """
        problem = kido.Problem(robot, 1.0, 3)
        problem.add_running_cost(kido.TorqueCost(robot, 1.0))
        options = kido.SolverOptions()
        options.max_iterations = 10**8
        assert kido.Solver(problem, options).solve().converged
        """
    )
