"""The SAM with a complex frequency (`specdyn.sam.window`): systems with non-rational
memory terms (Fractional, FrequencyDependent) through the surrogate and the exponential
window, and its error estimate, plans and threads.

References, none of them specdyn's general path: the exact rational path on the same
physics given as Maxwell terms (itself against lsim on an augmented state space, in
test_memory.py), numerical Laplace inversion (mpmath Talbot at 60 digits) of
``U(s) = D(s)^-1 [F(s) + M v0 - D(0) u0 / s] + u0 / s``, the viscous system for a dashpot
given as a general g. The window's pieces are tested module by module in
tests/test_laplace_*.py.
"""

import warnings

import mpmath as mp
import numpy as np
import pytest
import scipy.fft
from hypothesis import given
from hypothesis import strategies as st

import specdyn as sd
from specdyn._plans import plans_of
from specdyn.loads import as_load
from specdyn.sam.window import WINDOW_CACHE_BYTES, solve_window
from test_memory import (
    K1,
    U0,
    V0,
    C,
    K,
    M,
    general_maxwell_system,
    maxwell_system,
    memory_systems,
    record,
    relative,
)


@pytest.mark.parametrize("interpolation", ["foh", "zoh"])
def test_general_path_equals_rational_path(interpolation):
    t, f = record()
    rational = sd.solve(maxwell_system(), t, f, U0, V0, interpolation=interpolation)
    general = sd.solve(general_maxwell_system(), t, f, U0, V0, interpolation=interpolation)
    assert general.info["path"] == "complex frequency"
    for q in "uv":
        assert relative(getattr(general, q), getattr(rational, q)) <= 1e-6
    assert relative(general.a, rational.a) <= 1e-4  # a converges more slowly (see docs)
    true_error = np.abs(general.u - rational.u).max()
    assert true_error <= general.info["error_estimate"]


@pytest.mark.parametrize("n", [2, 5])
def test_general_path_dofs_and_batches_equal_rational_rows(n):
    """A batch of records and a subset of dofs on the general path (Maxwell terms given as
    general g on n dofs, n = 5 going through LAPACK's inverses) against the rational path's
    full solution."""
    rng = np.random.default_rng(n)
    mass = np.diag(rng.uniform(0.5, 5.0, n))
    stiffness = np.diag(rng.uniform(100.0, 3000.0, n))
    stiffness[:-1, 1:] -= np.diag(np.full(n - 1, 50.0))
    stiffness[1:, :-1] -= np.diag(np.full(n - 1, 50.0))
    damping = 0.02 * stiffness
    v = rng.standard_normal((n, 2))
    pattern, tau = v @ v.T * 80.0, 0.03

    def two(s):
        return 0.5 * s * tau / (1 + s * tau) + 0.5 * s * 10 * tau / (1 + s * 10 * tau)

    branches = [sd.Maxwell(0.5 * pattern, tau), sd.Maxwell(0.5 * pattern, 10 * tau)]
    rational = sd.System(mass, damping, stiffness, memory=branches)
    general = sd.System(mass, damping, stiffness, memory=[sd.FrequencyDependent(pattern, two, 0.0)])
    t = 0.01 * np.arange(120)
    f = rng.standard_normal((3, n, t.size)) * 10.0
    u0, v0 = rng.standard_normal(n) * 0.01, rng.standard_normal(n) * 0.1
    exact = sd.solve(rational, t, f, u0, v0, interpolation="foh")
    rows = [n - 1, 0]
    res = sd.solve(general, t, f, u0, v0, interpolation="foh", dofs=rows)
    assert res.u.shape == (3, 2, t.size)
    for q in "uv":
        assert relative(getattr(res, q), getattr(exact, q)[:, rows]) <= 1e-6


def _undamped_far_above_nyquist(omega=374.0):
    """An undamped SDOF at 5 times the Nyquist frequency (73 rad/s; or `omega`) whose three
    Maxwell branches come as one general g (and the same as Maxwell terms), with its record."""
    m, k, P = 1.0, omega**2 - 150.0, 150.0
    taus, weights = [1.1, 0.018, 0.011], [0.6, 0.25, 0.85]
    t = 0.043 * np.arange(1400)
    f = np.random.default_rng(0).standard_normal((1, t.size)) * 10.0

    def g(s):
        return sum(w * s * x / (1 + s * x) for w, x in zip(weights, taus))

    rational = sd.System(
        m, 0.0, k, memory=[sd.Maxwell([[w * P]], x) for w, x in zip(weights, taus)]
    )
    general = sd.System(m, 0.0, k, memory=[sd.FrequencyDependent([[P]], g, 0.0)])
    exact = sd.solve(rational, t, f, [0.01], [0.1], interpolation="foh")
    return general, t, f, exact


def test_general_path_short_record_with_a_dashpot_is_bounded():
    """The case hypothesis found (16 samples at 0.056 s, a dashpot and three Maxwell
    branches in one g): with 9 pairs of alias bands the error was 9e-10 of the peak and the
    estimate 2.8 times lower; a short record sums its bands to SHORT_BAND_TOLERANCE."""
    rng = np.random.default_rng(9)
    mass = np.diag([4.74375248, 2.80097399, 4.89309668, 0.86376211])
    pattern = np.array(
        [
            [657.28098805, 351.4374663, -271.08373126, 354.1699152],
            [351.4374663, 949.03891447, -465.44360902, 165.75807789],
            [-271.08373126, -465.44360902, 406.73295356, -82.44958095],
            [354.1699152, 165.75807789, -82.44958095, 304.36996801],
        ]
    )
    stiffness = 100.0 * np.eye(4)
    taus, weights = 10.0 ** rng.uniform(-3, 1, 3), rng.uniform(0.2, 1.0, 3)
    dashpot = 0.03125

    def g(s):
        return dashpot * s + sum(w * s * x / (1 + s * x) for w, x in zip(weights, taus))

    branches = [sd.Maxwell(w * pattern, x) for w, x in zip(weights, taus)]
    rational = sd.System(mass, dashpot * pattern, stiffness, memory=branches)
    general = sd.System(mass, 0 * mass, stiffness, memory=[sd.FrequencyDependent(pattern, g, 0.0)])
    t = 10.0**-1.25 * np.arange(16)
    f = rng.standard_normal((4, 16)) * 10.0
    u0, v0 = rng.standard_normal(4) * 0.01, rng.standard_normal(4) * 0.1
    exact = sd.solve(rational, t, f, u0, v0, interpolation="foh", method="statespace")
    res = sd.solve(general, t, f, u0, v0, interpolation="foh")
    error = np.abs(res.u - exact.u).max()
    assert error <= res.info["error_estimate"] <= 20 * max(error, 1e-10 * np.abs(res.u).max())
    assert error <= 1e-9 * np.abs(exact.u).max()


def test_general_path_undamped_mode_far_above_nyquist():
    """The resonance sits on an alias band, which the alias grid must resolve (once 3400 %
    off with no sign but info): within 1e-6 of the exact rational path and within its
    estimate."""
    general, t, f, exact = _undamped_far_above_nyquist()
    res = sd.solve(general, t, f, [0.01], [0.1], interpolation="foh")
    error = np.abs(res.u - exact.u).max()
    assert error <= 1e-6 * np.abs(exact.u).max()
    assert error <= res.info["error_estimate"]


@pytest.mark.parametrize("omega", [2900.0, 5800.0])
def test_general_path_warns_when_its_estimate_is_large(omega):
    """The same system with its mode 40 and 80 times above the Nyquist frequency: the
    alias bands fall off so slowly that all the pairs allowed leave about 1e-5 and 10 % of
    the response: a RuntimeWarning, and the estimate still bounds the error."""
    general, t, f, exact = _undamped_far_above_nyquist(omega)
    with pytest.warns(RuntimeWarning, match="error estimate"):
        res = sd.solve(general, t, f, [0.01], [0.1], interpolation="foh")
    error = np.abs(res.u - exact.u).max()
    assert error > 1e-6 * np.abs(exact.u).max()  # the warning is due
    assert error <= res.info["error_estimate"]


def test_general_exact_load_equals_rational():
    t = 0.01 * np.arange(200)
    load = sd.PiecewiseLinear(
        [0.0, 0.4137, 1.99], [[10.0, -30.0, 5.0], [0.0, 0.0, 0.0], [0.0, 20.0, 0.0]]
    )
    rational = sd.solve(maxwell_system(), t, load, U0, V0, interpolation="exact")
    general = sd.solve(general_maxwell_system(), t, load, U0, V0, interpolation="exact")
    assert relative(general.u, rational.u) <= 1e-6


def test_frequency_dependent_dashpot_equals_viscous():
    C2 = 30.0 * np.array([[1.0, -1.0, 0.0], [-1.0, 1.0, 0.0], [0.0, 0.0, 0.0]])
    t, f = record()
    viscous = sd.solve(sd.System(M, C + C2, K), t, f, U0, V0, interpolation="foh")
    system = sd.System(M, C, K, memory=[sd.FrequencyDependent(C2, lambda s: s, 0.0)])
    general = sd.solve(system, t, f, U0, V0, interpolation="foh")
    for q in "uva":
        assert relative(getattr(general, q), getattr(viscous, q)) <= 1e-6


@pytest.mark.parametrize("alpha", [0.3, 0.5, 0.7])
def test_fractional_sdof_against_talbot(alpha):
    """u of a fractional SDOF with non-zero relaxed ICs under F0 + a t (exact load)."""
    m, c, k, k1, tau = 1.0, 0.1, 100.0, 20.0, 0.1
    u0, v0, F0, a = 0.01, 0.2, 1.0, 0.5
    t = 0.02 * np.arange(256)
    load = sd.PiecewiseLinear([0.0, t[-1]], [[F0, F0 + a * t[-1]]])
    system = sd.System(m, c, k, memory=[sd.Fractional([[k1]], tau, alpha)])
    res = sd.solve(system, t, load, [u0], [v0], interpolation="exact")
    mp.mp.dps = 60

    def U(s):
        D = m * s**2 + c * s + k + k1 * (s * tau) ** alpha
        return (F0 / s + a / s**2 + m * v0 - k * u0 / s) / D + u0 / s

    pick = np.arange(8, t.size, 16)
    ref = np.array([float(mp.invertlaplace(U, float(x), method="talbot")) for x in t[pick]])
    error = np.abs(res.u[0, pick] - ref).max()
    assert error <= 1e-6 * np.abs(ref).max()
    assert error <= res.info["error_estimate"]


def test_fractional_two_dof_u_v_a_against_talbot():
    """u, v and a of a 2-dof system with a fractional term (not proportional to K) under a
    first-order hold of random samples, non-zero relaxed ICs: against Talbot on
    U(s) = D^-1 [F(s) + M v0 - D(0) u0 / s] + u0 / s, sU - u0 and s^2 U - s u0 - v0."""
    mass = np.diag([2.0, 1.0])
    damping = np.array([[0.6, -0.2], [-0.2, 0.4]])
    stiffness = np.array([[300.0, -100.0], [-100.0, 150.0]])
    pattern = np.array([[40.0, 0.0], [0.0, 10.0]])
    tau, alpha = 0.05, 0.5
    u0, v0 = np.array([0.01, -0.005]), np.array([0.0, 0.2])
    t = 0.02 * np.arange(64)
    f = np.random.default_rng(11).standard_normal((2, t.size)) * 5.0
    system = sd.System(mass, damping, stiffness, memory=[sd.Fractional(pattern, tau, alpha)])
    res = sd.solve(system, t, f, u0, v0, interpolation="foh")
    mp.mp.dps = 40
    slopes = np.diff(f, axis=1) / 0.02  # foh: the last value holds after the record
    turns = np.diff(np.concatenate([slopes, np.zeros((2, 1))], axis=1), axis=1)

    known: dict = {}

    def transform(s, dof, order, at):
        # Talbot's contour for a time is the same for every dof and order: U(s) made once
        if (s, at) not in known:
            known[s, at] = displacements(s, at)
        U = known[s, at][dof] + u0[dof] / s
        return [U, s * U - u0[dof], s**2 * U - s * u0[dof] - v0[dof]][order]

    def displacements(s, at):
        # knots after `at` do not act before it (and their e^{-s t_k} would spoil Talbot's
        # contour in the left half-plane)
        after = [k for k in range(t.size - 1) if t[k + 1] < at]
        D = [
            [
                mass[i, j] * s**2
                + damping[i, j] * s
                + stiffness[i, j]
                + pattern[i, j] * (s * tau) ** alpha
                for j in range(2)
            ]
            for i in range(2)
        ]
        F = [
            f[i, 0] / s
            + slopes[i, 0] / s**2
            + sum(turns[i, k] * mp.exp(-s * t[k + 1]) for k in after) / s**2
            for i in range(2)
        ]
        D0u0 = stiffness @ u0
        B = [F[i] + (mass @ v0)[i] - D0u0[i] / s for i in range(2)]
        det = D[0][0] * D[1][1] - D[0][1] * D[1][0]
        return [(D[1][1] * B[0] - D[0][1] * B[1]) / det, (D[0][0] * B[1] - D[1][0] * B[0]) / det]

    pick = np.array([3, 17, 40, 63])
    for order, name in enumerate("uva"):
        ours = getattr(res, name)
        for dof in range(2):
            ref = [
                float(
                    mp.invertlaplace(
                        lambda s, x=x, d=dof, q=order: transform(s, d, q, x),
                        float(x),
                        method="talbot",
                    )
                )
                for x in t[pick]
            ]
            scale = np.abs(ours[dof]).max()
            assert np.abs(ours[dof, pick] - ref).max() <= 1e-6 * scale, (name, dof)
            if name == "u":
                assert np.abs(ours[dof, pick] - ref).max() <= res.info["error_estimate"]


@given(memory_systems(), st.sampled_from(["foh", "zoh"]), st.integers(8, 120))
def test_property_general_path_equals_rational_path(case, interpolation, n_t):
    """The general (complex-frequency) path on Maxwell terms given as FrequencyDependent,
    against the exact rational path: the error estimate at least the true error (round-off
    apart), and u within 1e-4 of its peak (1e-6 and better on the paper's system:
    `test_general_path_equals_rational_path`)."""
    mass, damping, stiffness, terms, seed = case
    n = mass.shape[0]
    rng = np.random.default_rng(seed + 2)
    t = 0.02 * np.arange(n_t)
    f = rng.standard_normal((n, n_t)) * 10.0
    u0, v0 = rng.standard_normal(n) * 0.01, rng.standard_normal(n) * 0.1
    # each general term is two Maxwell branches (tau and 10 tau) in one g, which no single
    # Maxwell term of the surrogate fits: the remainder is not trivial
    rational, general = _two_branch_systems(mass, damping, stiffness, terms)
    exact = sd.solve(rational, t, f, u0, v0, interpolation=interpolation)
    res = sd.solve(general, t, f, u0, v0, interpolation=interpolation)
    error = np.abs(res.u - exact.u).max()
    peak = np.abs(exact.u).max()
    estimate = res.info["error_estimate"]
    # the estimate bounds the error, and is within 20 times the larger of it and the
    # window's round-off (`ROUNDOFF_GROWTH` eps |u| grown by exp(sigma t), ROUNDOFF_FLOOR):
    # at most 7.3 on 400 random systems, but hypothesis found 10.3 (the 10 is not met)
    assert error <= estimate
    floor = _estimate_floor(n_t) * np.abs(res.u).max()
    assert estimate <= 20 * max(error, floor)
    # the error itself is that of the alias bands left out (at most MAX_BANDS pairs: slow for
    # a stiff, undamped mode above the Nyquist frequency)
    assert error <= 1e-4 * peak


@given(
    memory_systems(),
    st.floats(-2.5, -1.2),
    st.integers(16, 600),
    st.floats(0.0, 0.05),
    st.sampled_from(["foh", "zoh"]),
)
def test_property_general_law_with_a_dashpot_and_three_branches(
    case, log_dt, n_t, dashpot, reading
):
    """A harder general g: a dashpot and three Maxwell branches of spread tau in one law,
    time steps from 0.003 to 0.06 s (modes far above the Nyquist frequency among them),
    against the same law as a dashpot and Maxwell terms on the rational path: the estimate
    at least half the error (hypothesis found it 22 % low once, on 22 samples at 0.042 s:
    1.6e-10 of the peak against 1.2e-10, and 2.8 times low on 16 samples at 0.056 s with a
    dashpot, before short records summed their bands to SHORT_BAND_TOLERANCE), and the
    error within 1e-4 of the peak unless a RuntimeWarning said that the estimate is large."""
    mass, damping, stiffness, terms, seed = case
    rng = np.random.default_rng(seed + 5)
    n = mass.shape[0]
    pattern = terms[0][0]
    taus, weights = 10.0 ** rng.uniform(-3, 1, 3), rng.uniform(0.2, 1.0, 3)

    def g(s):
        return dashpot * s + sum(w * s * x / (1 + s * x) for w, x in zip(weights, taus))

    branches = [sd.Maxwell(w * pattern, x) for w, x in zip(weights, taus)]
    rational = sd.System(mass, damping + dashpot * pattern, stiffness, memory=branches)
    general = sd.System(mass, damping, stiffness, memory=[sd.FrequencyDependent(pattern, g, 0.0)])
    t = 10.0**log_dt * np.arange(n_t)
    f = rng.standard_normal((n, n_t)) * 10.0
    u0, v0 = rng.standard_normal(n) * 0.01, rng.standard_normal(n) * 0.1
    exact = sd.solve(rational, t, f, u0, v0, interpolation=reading)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")  # a large estimate is said: a RuntimeWarning
        res = sd.solve(general, t, f, u0, v0, interpolation=reading)
    error = np.abs(res.u - exact.u).max()
    assert error <= 2 * res.info["error_estimate"]
    # unless it said so (the nightly sweep found 1.9e-4 of the peak, warned, with 32 pairs of
    # bands for undamped modes eight times above the Nyquist frequency)
    if not any(issubclass(w.category, RuntimeWarning) for w in caught):
        assert error <= 1e-4 * np.abs(exact.u).max()


def _two_branch(weight, tau):
    """g of two Maxwell branches (tau and 10 tau) on one matrix: a law that the general
    path's surrogate does not fit exactly, so that the remainder is not round-off."""
    return lambda s: weight * (s * tau / (1 + s * tau) + s * 10 * tau / (1 + s * 10 * tau))


def _two_branch_systems(mass, damping, stiffness, terms):
    """(rational, general): each term (P, tau) as the Maxwell terms 0.5 P at tau and 10 tau
    on the rational path, and as one `_two_branch` law on the general path."""
    rational = sd.System(
        mass,
        damping,
        stiffness,
        memory=[sd.Maxwell(0.5 * P, x) for P, tau in terms for x in (tau, 10 * tau)],
    )
    general = sd.System(
        mass,
        damping,
        stiffness,
        memory=[sd.FrequencyDependent(P, _two_branch(0.5, tau), 0.0) for P, tau in terms],
    )
    return rational, general


def _estimate_floor(n_t):
    """The general path's estimate of round-off, relative to |u|, on n_t samples:
    ROUNDOFF_GROWTH eps grown by exp(sigma t) to the end of the record, plus ROUNDOFF_FLOOR
    (sigma from the padded period, as the module documents it)."""
    from specdyn.sam import window

    n_pad = scipy.fft.next_fast_len(
        max(int(np.ceil(window.PAD_FACTOR * n_t)), window.MIN_PERIOD), real=True
    )
    sigma_t = np.log(1.0 / window.SPECTRUM_ACCURACY) * (n_t - 1) / (n_pad + n_t)
    return window.ROUNDOFF_GROWTH * np.finfo(float).eps * np.exp(sigma_t) + window.ROUNDOFF_FLOOR


@pytest.mark.parametrize("zeta", [0.2, 0.002])
@pytest.mark.parametrize("interpolation", ["foh", "zoh", "exact", "exact on the samples"])
def test_general_path_long_record_against_rational(zeta, interpolation):
    """A long record (4096 samples, 1 and 3 dofs), where band 0 is interpolated on the
    alias grid wherever that is exact to round-off and evaluated bin by bin elsewhere
    (resonances: a lightly damped one too; the branch point at s = 0), under held samples
    and exact piecewise-linear loads (knots between the samples; a knot at every sample,
    which reads as a first-order hold of its samples): the general path
    equals the exact rational path within its error estimate and 1e-7 of the peak, and both
    kinds of segment were used (band 0's plans, kept with the model, say which segments are
    evaluated bin by bin)."""
    t = 0.01 * np.arange(4096)
    rng = np.random.default_rng(11)
    for n in (1, 3):
        mass, stiffness = M[:n, :n], K[:n, :n]
        damping = 2 * zeta * np.sqrt(stiffness[0, 0] / mass[0, 0]) * mass
        pattern = K1[:n, :n] if n > 1 else np.array([[800.0]])
        f = rng.standard_normal((n, t.size)) * 50.0
        reading = "exact" if interpolation.startswith("exact") else interpolation
        if interpolation == "exact":  # knots between the samples, and a jump
            knots = np.sort(rng.uniform(0.0, t[-1], 40))
            values = rng.standard_normal((n, knots.size)) * 50.0
            f = sd.PiecewiseLinear(np.insert(knots, 20, knots[20]), np.insert(values, 20, 0.0, 1))
        elif interpolation == "exact on the samples":  # a knot at every sample
            f = sd.PiecewiseLinear(t, f)
        rational, general = _two_branch_systems(mass, damping, stiffness, [(pattern, 0.02)])
        exact = sd.solve(rational, t, f, U0[:n], V0[:n], interpolation=reading)
        res = sd.solve(general, t, f, U0[:n], V0[:n], interpolation=reading)
        store = plans_of(general)
        # (sums, bin by bin?, transfer) of band 0, one for each evaluation (sigma)
        used = [store.get(key, lambda: None)[1] for key in store.keys() if "band zero" in key]
        for q in "uv":
            error = np.abs(getattr(res, q) - getattr(exact, q)).max()
            assert error <= res.info["error_estimates"][q]
            assert error <= 1e-7 * np.abs(getattr(exact, q)).max()
        assert any(x.any() for x in used) and any((~x).any() for x in used)
        if interpolation == "exact on the samples":  # the same function as their foh
            held = sd.solve(general, t, f.values, U0[:n], V0[:n], interpolation="foh")
            assert relative(res.u, held.u) <= 1e-12


def test_general_path_dashpot_long_record_round_off_pairs():
    """A dashpot given as a general g leaves a remainder of round-off only (its alias pairs
    are not measured, band 0 is interpolated nearly everywhere): over 4096 samples it equals
    the viscous system with the dashpot added, u, v and a."""
    C2 = 30.0 * np.array([[1.0, -1.0, 0.0], [-1.0, 1.0, 0.0], [0.0, 0.0, 0.0]])
    t, f = record(n=4096)
    viscous = sd.solve(sd.System(M, C + C2, K), t, f, U0, V0, interpolation="foh")
    system = sd.System(M, C, K, memory=[sd.FrequencyDependent(C2, lambda s: s, 0.0)])
    general = sd.solve(system, t, f, U0, V0, interpolation="foh")
    assert general.info["bands"] == 2
    for q in "uva":
        assert relative(getattr(general, q), getattr(viscous, q)) <= 1e-9


@given(
    memory_systems(),
    st.integers(1024, 6000),
    st.floats(-2.5, -1.5),
    st.sampled_from(["foh", "zoh"]),
)
def test_property_general_path_long_records(case, n_t, log_dt, interpolation):
    """Long records (band 0 partly on the alias grid): the general path on two Maxwell
    branches in one g against the exact rational path: the estimate at least the error and
    within 20 times the larger of it and the round-off part, the error within 1e-6 of the
    peak unless a RuntimeWarning said otherwise."""
    mass, damping, stiffness, terms, seed = case
    n = mass.shape[0]
    rng = np.random.default_rng(seed + 3)
    dt = 10.0**log_dt
    t = dt * np.arange(n_t)
    f = rng.standard_normal((n, n_t)) * 10.0
    u0, v0 = rng.standard_normal(n) * 0.01, rng.standard_normal(n) * 0.1
    rational, general = _two_branch_systems(mass, damping, stiffness, terms)
    exact = sd.solve(rational, t, f, u0, v0, interpolation=interpolation)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = sd.solve(general, t, f, u0, v0, interpolation=interpolation)
    error = np.abs(res.u - exact.u).max()
    estimate = res.info["error_estimate"]
    floor = _estimate_floor(n_t) * np.abs(res.u).max()
    assert error <= estimate <= 20 * max(error, floor)
    if not any(issubclass(w.category, RuntimeWarning) for w in caught):
        assert error <= 1e-6 * np.abs(exact.u).max()


def _window_cases():
    """Records of two lengths on one model: held samples of two kinds, a load with much
    more high-frequency content (another number of alias bands), an exact load with knots
    between the samples (its pairs are not kept), and a batch."""
    rng = np.random.default_rng(21)
    cases = []
    for n in (300, 1000):
        t = 0.01 * np.arange(n)
        f = rng.standard_normal((3, n)) * 50.0
        cases += [(t, f, "foh"), (t, f, "zoh"), (t, np.cumsum(f, axis=1) * 0.1, "foh")]
        knots = np.sort(rng.uniform(0.0, t[-1], 12))
        load = sd.PiecewiseLinear(knots, rng.standard_normal((3, knots.size)) * 50.0)
        cases += [(t, load, "exact"), (t, rng.standard_normal((2, 3, n)) * 50.0, "foh")]
    return cases


def _fractional_system():
    return sd.System(M, C, K, memory=[sd.Fractional(0.3 * K, 0.05, 0.5)])


def _solve_case(system, case):
    t, f, interpolation = case
    u0 = U0 if np.ndim(f) != 3 else np.stack([U0, -U0])
    return sd.solve(
        system, t, f, u0, V0 if np.ndim(f) != 3 else np.stack([V0, V0]), interpolation=interpolation
    )


def test_general_path_plans_kept_equal_plans_made_afresh():
    """The window's plans (alias grid, band 0's transfer, each pair of bands' sums) are kept
    in the plan cache with the system's: one model solved for several records in turn
    (each after the others' plans were kept) gives what a new System gives for each record
    alone, to round-off; the plans are read-only, and `forget` releases them."""
    shared = _fractional_system()
    cases = _window_cases()
    kept = [_solve_case(shared, case) for case in cases]
    again = [_solve_case(shared, case) for case in reversed(cases)][::-1]
    store = plans_of(shared)
    window_keys = [k for k in store.keys() if "window" in k]
    assert any("pair" in k for k in window_keys) and any("band zero" in k for k in window_keys)
    for key in window_keys:
        plan = store.get(key, lambda: None)
        for item in plan if isinstance(plan, tuple) else (plan,):
            if isinstance(item, np.ndarray):
                assert not item.flags.writeable
    for case, first, second in zip(cases, kept, again):
        alone = _solve_case(_fractional_system(), case)
        for res in (first, second):
            for q in "uva":
                assert relative(getattr(res, q), getattr(alone, q)) <= 1e-13
            assert res.info["bands"] == alone.info["bands"]
            assert res.info["error_estimate"] == pytest.approx(
                alone.info["error_estimate"], rel=1e-9
            )
    shared.forget()
    assert len(plans_of(shared)) == 0


def _window_alone(system, case, cache_bytes=WINDOW_CACHE_BYTES):
    """u, v, a (batch, n, n_t) and info of the complex-frequency SAM (`solve_window`) on one
    of `_window_cases`, its plans kept with the model when band 0's transfer takes at most
    `cache_bytes`."""
    t, f, interpolation = case
    u0 = U0 if np.ndim(f) != 3 else np.stack([U0, -U0])
    v0 = V0 if np.ndim(f) != 3 else np.stack([V0, V0])
    return solve_window(
        system,
        t,
        (t[-1] - t[0]) / (t.size - 1),
        as_load(f, system.n_dof, t),
        u0,
        v0,
        dofs=None,
        interpolation=interpolation,
        workers=None,
        solve_surrogate=lambda base: sd.solve(base, t, f, u0, v0, interpolation=interpolation),
        cache_bytes=cache_bytes,
    )


def test_general_path_without_kept_plans_gives_the_same():
    """A model too large for its window's plans to be kept (`cache_bytes` 0: none kept) is
    solved block by block: the same answer as with kept plans, to round-off (the check sums
    its pairs in another order: its estimate agrees to 1e-9)."""
    for case in _window_cases():
        kept_on, fresh_on = _fractional_system(), _fractional_system()
        kept = _window_alone(kept_on, case)
        fresh = _window_alone(fresh_on, case, cache_bytes=0)
        assert [k for k in plans_of(kept_on).keys() if "window" in k]
        assert not [k for k in plans_of(fresh_on).keys() if "window" in k]
        for q in range(3):  # u, v, a
            assert relative(fresh[q], kept[q]) <= 1e-13
        assert fresh[3]["bands"] == kept[3]["bands"]
        assert fresh[3]["error_estimate"] == pytest.approx(kept[3]["error_estimate"], rel=1e-9)


def test_general_path_one_model_shared_by_eight_threads():
    """One model with a fractional term solved by eight threads at once, every record
    several times in a mixed order while its plans are made and kept: each answer equals
    that of a new System solved alone."""
    import concurrent.futures

    cases = _window_cases()
    alone = [_solve_case(_fractional_system(), case) for case in cases]
    shared = _fractional_system()
    jobs = [k % len(cases) for k in range(3 * len(cases))]
    with concurrent.futures.ThreadPoolExecutor(max_workers=8) as pool:
        results = list(pool.map(lambda k: _solve_case(shared, cases[k]), jobs))
    for k, res in zip(jobs, results):
        for q in "uv":
            assert relative(getattr(res, q), getattr(alone[k], q)) <= 1e-13


def test_general_path_knots_between_samples_each_pair_once(monkeypatch):
    """With knots between the samples, each pair of alias bands adds its part of the load to
    the spectrum band by band: in each evaluation (each sigma) every pair is summed once."""
    import specdyn.sam.window as window

    calls = []
    original = window._Window._bands

    def spy(self, sigma, grid, pairs, omega, spectrum, ask=False):
        calls.append((sigma, tuple(pairs)))
        return original(self, sigma, grid, pairs, omega, spectrum, ask)

    monkeypatch.setattr(window._Window, "_bands", spy)
    t = 0.01 * np.arange(1000)
    rng = np.random.default_rng(3)
    knots = np.sort(rng.uniform(0.0, t[-1], 12))
    load = sd.PiecewiseLinear(knots, rng.standard_normal((3, knots.size)) * 50.0)
    res = sd.solve(_fractional_system(), t, load, U0, V0, interpolation="exact")
    by_sigma: dict = {}
    for sigma, pairs in calls:
        by_sigma.setdefault(sigma, []).extend(pairs)
    assert len(by_sigma) == 2  # the solve and its check
    for pairs in by_sigma.values():
        assert sorted(pairs) == list(range(1, len(pairs) + 1))
    assert max(len(p) for p in by_sigma.values()) > res.info["bands"]  # the check's extra
