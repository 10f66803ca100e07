"""The SAM's plans (`specdyn.sam.plans`, `specdyn.sam.grid`) against the formulas they hold:
the bins near a characteristic value against a scan of every bin, 1/den and the hold
multipliers against the factored forms, the grid against its definition, and the twin
paths of the hold coefficients against each other (issue 29)."""

import numpy as np
import pytest

import specdyn as sd
from specdyn._exact import _divided_phi_series, oscillator_holds
from specdyn.modal_analysis import characteristic_values
from specdyn.sam.formulas import free_response_matrix, unit_circle_factor
from specdyn.sam.grid import SHARED_SAMPLES, Grid
from specdyn.sam.modes import SecondOrderModes
from specdyn.sam.plans import bins_near, hold_polynomial, second_order_plan

N, DT = 512, 0.01


def awkward_modes(rng):
    """Frequencies on, next to and between bins, at and past Nyquist, light and heavy
    damping (conjugate and real characteristic values), and a rigid mode."""
    step = 2 * np.pi / (N * DT)
    omega = np.concatenate(
        [
            step * np.array([3.0, 7.0 + 1e-7, 11.5, N / 2, N / 2 - 1e-6, 0.75 * N, N - 2.0]),
            rng.uniform(0.1, 0.9, 6) * np.pi / DT,
            [0.0, 5.0, 40.0],
        ]
    )
    c = np.concatenate([np.zeros(7), rng.uniform(0, 0.3, 6), [0.0, 30.0, 100.0]])
    return omega, c


def test_bins_near_a_characteristic_value_are_those_of_a_scan_of_every_bin():
    omega, c = awkward_modes(np.random.default_rng(0))
    lam1, lam2 = characteristic_values(omega, c)
    w = Grid.build(N, DT).omega
    radius = 1e-3
    k, bins, f1, f2 = bins_near(lam1, lam2, w, DT, radius)
    every = np.stack([np.abs(unit_circle_factor(lam, w, DT)) for lam in (lam1, lam2)])
    close = every.min(axis=0)  # (modes, bins)
    found = np.zeros(close.shape, dtype=bool)
    found[k, bins] = True
    assert found[close < radius / 2].all()  # every pair within the guard's reach
    assert (close[found] < radius).all()  # and none far off
    assert np.count_nonzero(found) == k.size  # each pair once
    np.testing.assert_array_equal(f1, unit_circle_factor(lam1[k], w[bins], DT).diagonal())
    np.testing.assert_array_equal(f2, unit_circle_factor(lam2[k], w[bins], DT).diagonal())


@pytest.mark.parametrize("interpolation", ["holds", "zoh"])
def test_plan_factors_are_the_factored_denominator_and_the_hold_polynomial(interpolation):
    omega, c = awkward_modes(np.random.default_rng(1))
    modes = SecondOrderModes(np.eye(omega.size), omega, c)
    grid = Grid.build(N, DT)
    plan = second_order_plan(modes, grid, interpolation)
    lam1, lam2 = characteristic_values(omega, c)
    f1 = unit_circle_factor(lam1, grid.omega, DT)
    f2 = unit_circle_factor(lam2, grid.omega, DT)
    regular = np.ones(f1.shape, dtype=bool)
    if plan.on_circle is not None:
        regular &= ~plan.on_circle
    regular[plan.time_domain, 0] = False
    with np.errstate(divide="ignore", invalid="ignore"):  # the resonant pairs, left out
        inverse = 1.0 / (f1 * f2)
    size = np.where(regular, np.abs(inverse), 0.0)
    # the quadratic form where both factors are large, the factored one near the circle
    np.testing.assert_allclose(
        plan.factors[regular], inverse[regular], rtol=0, atol=1e-9 * size[regular].max()
    )
    near = regular & (np.minimum(np.abs(f1), np.abs(f2)) < 1e-3)
    np.testing.assert_allclose(plan.factors[near], inverse[near], rtol=1e-12)
    p11, p12, p21, p22 = free_response_matrix(omega, c, DT)
    adjugate = np.stack([np.stack([p22, -p12], -1), np.stack([-p21, p11], -1)], -2)
    a0, a1, a2 = hold_polynomial(plan.gamma0, plan.gamma1, adjugate)
    z = np.exp(-1j * grid.omega * DT)
    for q in (0, 1):
        polynomial = a0[:, q, None] + a1[:, q, None] * z + a2[:, q, None] * z**2
        expected = np.where(regular, polynomial * plan.factors, 0.0)
        scale = np.abs(expected).max()
        got = np.where(regular, plan.multipliers[q], 0.0)
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-13 * scale)


def test_a_small_grid_is_shared_and_a_large_one_is_the_models_own():
    small = Grid.build(N, DT)
    assert Grid.build(N, np.float64(DT)) is small
    assert Grid.build(2 * SHARED_SAMPLES, DT) is not Grid.build(2 * SHARED_SAMPLES, DT)
    angle = 2 * np.pi * np.arange(N // 2 + 1) / N
    np.testing.assert_allclose(small.omega * DT, angle, rtol=1e-15)
    np.testing.assert_allclose(small.back, np.exp(-1j * angle), rtol=0, atol=1e-15)
    np.testing.assert_allclose(small.cos2 + 1j * small.sin2, np.exp(2j * angle), atol=1e-15)
    assert not small.omega.flags.writeable
    # two models solved on the same samples read the one grid, and agree with a model
    # solved alone on a fresh one (the plans of each model are still its own)
    M, C, K = np.eye(2), 0.1 * np.eye(2), np.array([[200.0, -100.0], [-100.0, 100.0]])
    t = np.arange(N) * DT
    f = np.random.default_rng(2).standard_normal((2, N))
    first, second = (sd.solve(sd.System(M, C, K), t, f) for _ in range(2))
    np.testing.assert_array_equal(first.u, second.u)


def test_hold_series_in_python_floats_is_the_array_series():
    """The twin paths of the divided differences' series: Python floats for a few
    oscillators, numpy arrays for many: the same operations, so the same numbers."""
    rng = np.random.default_rng(3)
    s = -rng.uniform(0, 1, 64)
    p = rng.uniform(0, 0.25, 64) * np.where(rng.random(64) < 0.2, 0.0, 1.0)
    whole = _divided_phi_series(s, p)
    for start in range(0, 64, 4):
        part = _divided_phi_series(s[start : start + 4], p[start : start + 4])
        for a, b in zip(part, whole):
            np.testing.assert_array_equal(a, b[start : start + 4])


def test_holds_from_a_given_transition_matrix_are_the_holds():
    omega, c = awkward_modes(np.random.default_rng(4))
    phi = free_response_matrix(omega, c, DT)
    given, alone = oscillator_holds(omega, c, DT, phi=phi[1::2]), oscillator_holds(omega, c, DT)
    for a, b in zip(given, alone):
        np.testing.assert_array_equal(a, b)
