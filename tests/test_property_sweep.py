"""Property-based sweep over the edges: every method and interpolation against references.

Random systems of every kind the issue tracker has seen go wrong: classical and
non-classical damping, gyroscopic damping with repeated frequencies, rigid-body modes,
stiffness spreads up to 1e11, undamped and lightly damped modes next to a DFT bin,
critically damped and slow modes (|lam| T << 1), huge damping; odd, even and tiny N.
References are independent of specdyn: `statespace` (tested equal to `scipy.signal.lsim`)
for the holds and exact loads, and the exosystem matrix exponential of
`reference.trig_exact_expm` for the trigonometric interpolant.

The number of examples comes from the hypothesis profile (see conftest.py): "ci" by default,
``HYPOTHESIS_PROFILE=nightly`` for a long run.
"""

import numpy as np
from hypothesis import assume, given
from hypothesis import strategies as st

import reference as ref
import specdyn as sd

KINDS = (
    "classical",
    "non-classical",
    "gyroscopic, repeated frequencies",
    "rigid",
    "stiff",
    "undamped next to a bin",
    "lightly damped on a bin",
    "critically damped",
    "slow",
    "heavily damped",
)
#: The sweep's tolerance, relative to the largest |u| (and |v|) of the reference.
TOLERANCE = 1e-6


def _mass_and_basis(rng, n):
    M = np.diag(rng.uniform(0.5, 2.0, n))
    Q = np.linalg.qr(rng.standard_normal((n, n)))[0]
    root = np.sqrt(M)
    return M, root @ Q  # K = S diag(w^2) S^T: mass-normalised modes Phi = M^-1/2 Q, M Phi = S


def _from_modes(S, w2):
    K = S @ np.diag(w2) @ S.T
    return (K + K.T) / 2


@st.composite
def edge_cases(draw):
    """(M, C, K, t, kind): a system and a time grid on which it is hard."""
    kind = draw(st.sampled_from(KINDS))
    n = draw(st.integers(1, 3))
    n_t = draw(st.sampled_from([3, 4, 7, 16, 33, 64]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    dt = 10 ** rng.uniform(-3, -1)
    t = rng.uniform(-2, 2) + np.arange(n_t) * dt
    period = n_t * dt
    M, S = _mass_and_basis(rng, n)
    w2 = rng.uniform(1, 10, n) * (2 * np.pi / period) ** 2
    C = 0.02 * M + 1e-3 * dt * _from_modes(S, w2)  # light Rayleigh damping by default
    if kind == "non-classical":
        C = np.diag(rng.uniform(0, 5, n)) / period
    elif kind == "gyroscopic, repeated frequencies":
        w2 = np.full(n, w2[0])
        skew = rng.standard_normal((n, n))
        C = (skew - skew.T) / period + draw(st.sampled_from([0.0, 0.1])) * M / period
    elif kind == "rigid":
        w2[0] = 0.0
        C = draw(st.sampled_from([0.0, 0.3])) * M / period
    elif kind == "stiff":
        # a chain of springs, stiffest at the ground, whose stiffnesses spread over up to 11
        # decades. (A soft spring that only shows as the small difference of large entries,
        # or a K in a random basis, makes the soft modes ill-conditioned to eps ||K|| / w^2:
        # then every double-precision method, statespace too, loses those digits.)
        springs = (
            w2.mean() * 10.0 ** np.sort(rng.uniform(0, draw(st.sampled_from([6, 9, 11])), n))[::-1]
        )
        K = np.diag(springs)
        K[:-1, :-1] += np.diag(springs[1:])
        K -= np.diag(springs[1:], 1) + np.diag(springs[1:], -1)
        C = draw(st.sampled_from([0.02 * M, np.diag(rng.uniform(0, 1, n))]))
        return M, C, K, t, kind
    elif kind in ("undamped next to a bin", "lightly damped on a bin"):
        bin_ = int(rng.integers(1, n_t // 2 + 1))
        offset = 1 + draw(st.sampled_from([0.0, 1e-12, 1e-9, 1e-7, 1e-5, 1e-3]))
        if kind == "lightly damped on a bin":
            offset = 1.0
        w2[0] = (2 * np.pi * bin_ / period * offset) ** 2
        zeta = 0.0 if kind.startswith("undamped") else 1e-6
        C = np.zeros((n, n))
        if n > 1 or zeta:
            modal = np.full(n, 0.01)
            modal[0] = zeta
            C = _modal_damping(M, S, w2, modal)
    elif kind == "critically damped":
        if draw(st.booleans()):
            w2[0] = (10 ** rng.uniform(-7, -2) / dt) ** 2  # omega dt tiny
        modal = rng.uniform(0.01, 0.5, n)
        modal[0] = 1.0
        C = _modal_damping(M, S, w2, modal)
    elif kind == "slow":
        w2[0] = (10 ** rng.uniform(-6, -2) / period) ** 2
    elif kind == "heavily damped":
        C = 10 ** rng.uniform(2, 5) / dt * M
    K = _from_modes(S, w2)
    return M, C, K, t, kind


def _modal_damping(M, S, w2, zeta):
    # Phi = M^-1 S (mass-normalised modes of (K, M) with K = S diag(w2) S^T and S^T M^-1 S = I)
    mphi = S
    return mphi @ np.diag(2 * zeta * np.sqrt(w2)) @ mphi.T


def _assert_close(res, u, v, what):
    scale_u, scale_v = np.abs(u).max(), np.abs(v).max()
    err_u = np.abs(res.u - u).max() / scale_u
    err_v = np.abs(res.v - v).max() / scale_v
    assert np.all(np.isfinite(res.u)) and np.all(np.isfinite(res.v)), what
    assert err_u <= TOLERANCE and err_v <= TOLERANCE, f"{what}: errors u {err_u:.3g}, v {err_v:.3g}"


def _inputs(M, t, seed):
    rng = np.random.default_rng(seed)
    n = M.shape[0]
    return rng.standard_normal((n, t.size)) + 0.5, rng.standard_normal(n), rng.standard_normal(n)


def _solve_or_skip(system, t, force, u0, v0, **options):
    """A ValueError is allowed only where the method cannot reach: it must name a method."""
    try:
        return sd.solve(system, t, force, u0, v0, **options)
    except ValueError as exc:
        message = str(exc)
        assert "'statespace'" in message or "'modal'" in message, message
        assume(False)


@given(edge_cases(), st.sampled_from(["foh", "zoh"]), st.integers(0, 1000))
def test_sam_and_modal_equal_statespace_for_the_holds(case, interpolation, seed):
    M, C, K, t, kind = case
    system = sd.System(M, C, K)
    f, u0, v0 = _inputs(M, t, seed)
    reference = sd.solve(system, t, f, u0, v0, method="statespace", interpolation=interpolation)
    methods = ["sam"] + (["modal"] if system.is_classically_damped else [])
    for method in methods:
        res = _solve_or_skip(system, t, f, u0, v0, method=method, interpolation=interpolation)
        _assert_close(res, reference.u, reference.v, f"{kind}, {method} {interpolation}")


@given(edge_cases(), st.integers(0, 1000))
def test_sam_trig_equals_the_exact_interpolant_response(case, seed):
    M, C, K, t, kind = case
    system = sd.System(M, C, K)
    f, u0, v0 = _inputs(M, t, seed)
    res = _solve_or_skip(system, t, f, u0, v0, method="sam", interpolation="trig")
    u, v = ref.trig_exact_expm(M, C, K, t, f, u0, v0)
    _assert_close(res, u, v, f"{kind}, sam trig")


@given(edge_cases(), st.integers(0, 1000))
def test_sam_exact_load_equals_statespace(case, seed):
    M, C, K, t, kind = case
    system = sd.System(M, C, K)
    rng = np.random.default_rng(seed)
    times = np.sort(rng.uniform(t[0] - 0.1 * (t[-1] - t[0]), t[-1], 2 * t.size))
    times = np.concatenate([times[:2], times[1:]])  # one jump
    values = rng.standard_normal((M.shape[0], times.size))
    load = sd.PiecewiseLinear(times, values)
    u0, v0 = rng.standard_normal((2, M.shape[0]))
    reference = sd.solve(system, t, load, u0, v0, method="statespace", interpolation="exact")
    res = _solve_or_skip(system, t, load, u0, v0, method="sam", interpolation="exact")
    _assert_close(res, reference.u, reference.v, f"{kind}, sam exact")


@given(edge_cases(), st.sampled_from(["trig", "foh", "zoh"]), st.integers(0, 1000))
def test_a_batch_case_equals_the_case_alone(case, interpolation, seed):
    M, C, K, t, kind = case
    system = sd.System(M, C, K)
    rng = np.random.default_rng(seed)
    forces = rng.standard_normal((3,) + (M.shape[0], t.size))
    u0 = rng.standard_normal((3, M.shape[0]))
    batch = _solve_or_skip(system, t, forces, u0, None, interpolation=interpolation)
    for b in range(3):
        alone = sd.solve(system, t, forces[b], u0[b], interpolation=interpolation)
        scale = np.abs(alone.u).max()
        np.testing.assert_allclose(batch.u[b], alone.u, rtol=0, atol=1e-10 * scale)
