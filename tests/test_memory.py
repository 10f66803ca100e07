"""Frequency-dependent (memory) terms (`specdyn.memory`): Maxwell, Hysteretic, Fractional,
FrequencyDependent, and the exact rational path of Maxwell terms.

References, none of them specdyn's: lsim on an augmented state space built here with a full
internal vector per Maxwell term; D(i w) built by hand. The general (non-rational) path,
whose tests use the systems defined here, is tested in test_window.py.
"""

import pickle

import numpy as np
import pytest

import specdyn as sd
from reference import expm_maxwell_piecewise_linear, lsim_maxwell
from specdyn._plans import plans_of

PATTERN = np.array([[3.0, -2.0, 0.0], [-2.0, 3.0, -1.0], [0.0, -1.0, 3.0]])
M, C, K = np.diag([10.0, 10.0, 5.0]), 40.0 * PATTERN, 1000.0 * PATTERN
# two Maxwell terms whose patterns are not proportional to K: a damper between dofs 1 and
# 2, and one from dof 3 to the ground
K1 = 800.0 * np.array([[1.0, -1.0, 0.0], [-1.0, 1.0, 0.0], [0.0, 0.0, 0.0]])
K2 = np.diag([0.0, 0.0, 1500.0])
TERMS = [(K1, 0.02), (K2, 0.15)]
U0, V0 = np.array([0.01, -0.02, 0.015]), np.array([0.1, 0.0, -0.2])


def maxwell_system():
    return sd.System(M, C, K, memory=[sd.Maxwell(Kj, tau) for Kj, tau in TERMS])


def general_maxwell_system():
    """The same physics through the general (non-rational) path."""
    terms = [
        sd.FrequencyDependent(Kj, lambda s, tau=tau: s * tau / (1 + s * tau), 0.0)
        for Kj, tau in TERMS
    ]
    return sd.System(M, C, K, memory=terms)


def record(n=300, dt=0.01, seed=3):
    t = dt * np.arange(n)
    rng = np.random.default_rng(seed)
    return t, rng.standard_normal((3, n)) * np.array([[50.0], [0.0], [80.0]])


def relative(x, ref):
    return np.abs(x - ref).max() / np.abs(ref).max()


@pytest.mark.parametrize("method", ["sam", "statespace"])
@pytest.mark.parametrize("interpolation", ["foh", "zoh"])
def test_maxwell_samples_match_augmented_reference(method, interpolation):
    t, f = record()
    res = sd.solve(maxwell_system(), t, f, U0, V0, method=method, interpolation=interpolation)
    u, v = lsim_maxwell(M, C, K, TERMS, t, f, U0, V0, interp=interpolation == "foh")
    peak = np.abs(u).max()
    assert np.abs(res.u - u).max() <= 1e-9 * peak
    assert np.abs(res.v - v).max() <= 1e-9 * np.abs(v).max()


def test_maxwell_trig_matches_rational_state_space_on_the_interpolant():
    """trig: the SAM's exact response to the trigonometric interpolant, against DOP853 on
    the augmented state space driven by the interpolant itself."""
    from reference import dop853_states, maxwell_state_space, trig_interpolant

    t, f = record(n=64, dt=0.02)
    res = sd.solve(maxwell_system(), t, f, U0, V0, interpolation="trig")
    A, B = maxwell_state_space(M, C, K, TERMS)
    states = dop853_states(A, B, t, trig_interpolant(t, f), np.concatenate([U0, V0, U0, U0]))
    assert relative(res.u, states[:3]) <= 1e-9


@pytest.mark.parametrize("method", ["sam", "statespace"])
def test_maxwell_exact_piecewise_linear_load(method):
    """Breakpoints between the samples: lsim on the union of the output times and the
    breakpoints (the load is linear between them, so foh is exact there)."""
    t = 0.01 * np.arange(200)
    knots = np.array([0.0, 0.333, 0.9071, 1.5, 1.99])
    values = np.array([[0.0, 40.0, -25.0, 10.0, 0.0], [0.0] * 5, [20.0, 0.0, 30.0, -5.0, 5.0]])
    load = sd.PiecewiseLinear(knots, values)
    res = sd.solve(maxwell_system(), t, load, U0, V0, method=method, interpolation="exact")
    grid = np.union1d(t, knots)
    u = expm_maxwell_piecewise_linear(M, C, K, TERMS, grid, load.at(grid), U0, V0)
    at_t = np.searchsorted(grid, t)
    assert relative(res.u, u[:, at_t]) <= 1e-9


def test_frf_and_dynamic_stiffness_against_hand_built_matrices():
    tau, alpha = 0.05, 0.4
    Kf = 300.0 * np.eye(3)
    system = sd.System(M, C, K, memory=[sd.Maxwell(K1, 0.02), sd.Fractional(Kf, tau, alpha)])
    omega = np.array([0.0, 0.5, 3.0, 10.0, 40.0])
    s = 1j * omega
    D = np.array(
        [
            -(w**2) * M
            + 1j * w * C
            + K
            + (z * 0.02 / (1 + z * 0.02)) * K1
            + (z * tau) ** alpha * Kf
            for w, z in zip(omega, s)
        ]
    )
    assert np.abs(system.dynamic_stiffness(s) - D).max() <= 1e-12 * np.abs(D).max()
    H = system.frf(omega)
    assert np.abs(H - np.linalg.inv(D)).max() <= 1e-10 * np.abs(H).max()
    viscous = sd.System(M, C, K)
    Dv = np.array([-(w**2) * M + 1j * w * C + K for w in omega])
    assert (
        np.abs(viscous.frf(omega) - np.linalg.inv(Dv)).max()
        <= 1e-10 * np.abs(np.linalg.inv(Dv)).max()
    )
    one = sd.System(2.0, 0.4, 50.0)
    assert one.frf(3.0) == pytest.approx(1 / (50 - 2 * 9 + 0.4 * 3j), rel=1e-12)
    assert one.frf([1.0, 2.0]).shape == (2,)


@pytest.mark.parametrize("band", [(1.0, 100.0), (0.1, 1e4), (20.0, 30.0)])
def test_hysteretic_loss_factor_within_ten_percent(band):
    eta = 0.1
    term = sd.Hysteretic(np.eye(2), eta, band=band)
    w = np.geomspace(*band, 400)
    loss = term.g(1j * w).imag
    assert np.all(np.abs(loss / eta - 1) <= 0.1)
    assert term.g0 == 0.0 and abs(term.g(np.array([1e-9j]))[0]) < 1e-6  # causal: relaxed
    # Kramers-Kronig: the storage part rises with frequency across the band
    assert np.all(np.diff(term.g(1j * w).real) > 0)


def test_hysteretic_system_sam_equals_statespace():
    system = sd.System(M, C, K, memory=[sd.Hysteretic(0.2 * K, 0.15, band=(5.0, 60.0))])
    t, f = record(n=200)
    a = sd.solve(system, t, f, U0, V0, interpolation="foh")
    b = sd.solve(system, t, f, U0, V0, method="statespace")
    assert relative(a.u, b.u) <= 1e-9


def test_prony_fit_recovers_a_known_series():
    w = np.geomspace(0.5, 500.0, 60)
    taus, weights = np.array([0.3, 0.01]), np.array([2.0, 5.0])
    modulus = 1.5 + (weights * (1j * w[:, None] * taus) / (1 + 1j * w[:, None] * taus)).sum(axis=1)
    fit = sd.fit_prony(w, modulus.real, modulus.imag)
    assert fit.error <= 0.01
    assert np.abs(fit.modulus(w) - modulus).max() <= 0.01 * np.abs(modulus).max()
    assert fit.static == pytest.approx(1.5, rel=0.05)
    terms = fit.terms(np.eye(2))
    assert all(isinstance(term, sd.Maxwell) for term in terms)
    assert len(terms) == fit.weights.size


def test_pickled_memory_system_solves_the_same():
    system = maxwell_system()
    t, f = record(n=100)
    copy = pickle.loads(pickle.dumps(system))
    assert plans_of(copy) is not plans_of(system)
    a = sd.solve(system, t, f, U0, V0)
    b = sd.solve(copy, t, f, U0, V0)
    assert np.array_equal(a.u, b.u)


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: sd.Maxwell(np.eye(3), 0.0), "tau"),
        (lambda: sd.Maxwell(np.eye(3), -1.0), "tau"),
        (lambda: sd.Fractional(np.eye(3), 0.1, 1.0), "alpha"),
        (lambda: sd.Fractional(np.eye(3), 0.1, 0.0), "alpha"),
        (lambda: sd.Hysteretic(np.eye(3), 0.1, band=(10.0, 10.0)), "band"),
        (lambda: sd.Hysteretic(np.eye(3), 0.1, band=(10.0, 1.0)), "band"),
        (lambda: sd.Hysteretic(np.eye(3), -0.1, band=(1.0, 10.0)), "eta"),
        (lambda: sd.Maxwell(np.array([[1.0, 2.0], [0.0, 1.0]]), 0.1), "symmetric"),
        (lambda: sd.System(M, C, K, memory=[sd.Maxwell(np.eye(2), 0.1)]), r"memory\[0\]"),
        (lambda: sd.System(M, C, K, memory=[sd.Maxwell(np.eye(3), 0.1), "x"]), r"memory\[1\]"),
    ],
)
def test_bad_terms_are_refused(make, message):
    with pytest.raises((ValueError, TypeError), match=message):
        make()


def test_bad_callables_are_refused_naming_the_term():
    t, f = record(n=64)
    nan = sd.System(M, C, K, memory=[sd.FrequencyDependent(K1, lambda s: s * np.nan, 0.0)])
    with pytest.raises(ValueError, match=r"memory\[0\].*NaN"):
        sd.solve(nan, t, f, interpolation="foh")
    shape = sd.System(M, C, K, memory=[sd.FrequencyDependent(K1, lambda s: np.ones(3), 0.0)])
    with pytest.raises(ValueError, match=r"memory\[0\].*shape"):
        shape.frf([1.0, 2.0])


def test_methods_that_cannot_take_memory_say_which_can():
    t, f = record(n=64)
    rational, general = maxwell_system(), general_maxwell_system()
    for method in ("modal", "newmark"):
        with pytest.raises(ValueError, match="'sam' or 'statespace'"):
            sd.solve(rational, t, f, method=method)
    with pytest.raises(ValueError, match="non-rational.*'sam'"):
        sd.solve(general, t, f, method="statespace")
    with pytest.raises(ValueError, match="'trig' is not available.*'foh'"):
        sd.solve(general, t, f, interpolation="trig")


# --- property-based: random systems with Maxwell terms --------------------------------

from hypothesis import given  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@st.composite
def memory_systems(draw):
    n = draw(st.integers(1, 4))  # 4: the general path's inverses by LAPACK
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    mass = np.diag(rng.uniform(0.5, 5.0, n))
    spread = 10.0 ** draw(st.floats(0.0, 4.0))
    basis = np.linalg.qr(rng.standard_normal((n, n)))[0]
    stiffness = basis @ np.diag(rng.uniform(1.0, spread, n) * 100.0) @ basis.T
    if draw(st.booleans()):  # exactly symmetric (the general path's symmetric inverses)
        stiffness = (stiffness + stiffness.T) / 2
    damping = rng.uniform(0.0, 0.05) * stiffness * draw(st.sampled_from([0.0, 1.0]))
    terms = []
    for _ in range(draw(st.integers(1, 3))):
        v = rng.standard_normal((n, draw(st.integers(1, n))))
        pattern = v @ v.T * rng.uniform(1.0, 300.0)  # rank 1 .. n, not proportional to K
        tau = 10.0 ** draw(st.floats(-3.0, 0.5))
        terms.append((pattern, tau))
    return mass, damping, stiffness, terms, seed


@given(memory_systems(), st.sampled_from(["foh", "zoh"]), st.integers(3, 40))
def test_property_rational_sam_equals_augmented_reference(case, interpolation, n_t):
    mass, damping, stiffness, terms, seed = case
    n = mass.shape[0]
    rng = np.random.default_rng(seed + 1)
    dt = 0.02
    t = dt * np.arange(n_t)
    f = rng.standard_normal((n, n_t)) * 10.0
    u0, v0 = rng.standard_normal(n) * 0.01, rng.standard_normal(n) * 0.1
    system = sd.System(mass, damping, stiffness, memory=[sd.Maxwell(P, tau) for P, tau in terms])
    res = sd.solve(system, t, f, u0, v0, interpolation=interpolation)
    u, v = lsim_maxwell(
        mass, damping, stiffness, terms, t, f, u0, v0, interp=interpolation == "foh"
    )
    assert np.abs(res.u - u).max() <= 1e-8 * max(np.abs(u).max(), 1e-300)
    assert np.abs(res.v - v).max() <= 1e-8 * max(np.abs(v).max(), 1e-300)
