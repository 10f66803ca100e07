"""Laplace transforms of the loads at complex s (`specdyn.sam.laplace.transforms`): held
samples and exact piecewise-linear loads, against the transform of the same function
integrated segment by segment in mpmath (30 digits), written plainly here.

The function is the load as the SAM reads it from t0 on: zero- or first-order hold of the
samples (the last value holding after the record), or the piecewise-linear load itself
(its end values holding before its first and after its last knot).
"""

import mpmath as mp
import numpy as np
import pytest

import specdyn as sd
from specdyn.sam.laplace.transforms import _force_coefficients, _held_factors, _held_spectra

mp.mp.dps = 30


def plain_transform(knots, values, t0, s):
    """The Laplace transform at `s` (bins,) of the continuous piecewise-linear function
    through (knots, values) (k,), (n, k) (a knot given twice is a jump), from t0 on
    (time counted from t0), its end values holding before and after: (n, bins)."""
    n = values.shape[0]
    out = np.empty((n, s.size), dtype=complex)
    for j, s_j in enumerate(s):
        z = mp.mpc(s_j.real, s_j.imag)
        for i in range(n):
            total = mp.mpc(0)
            # pieces [a, b] from t0: before the first knot, between knots, after the last
            pieces = [(t0, knots[0], values[i, 0], values[i, 0])]
            pieces += [
                (knots[k], knots[k + 1], values[i, k], values[i, k + 1])
                for k in range(knots.size - 1)
            ]
            for a, b, ya, yb in pieces:
                if b <= t0 or b <= a:
                    continue
                start = max(a, t0)
                slope = mp.mpf(yb - ya) / mp.mpf(b - a)
                y_start = mp.mpf(ya) + slope * (mp.mpf(start) - mp.mpf(a))
                h = mp.mpf(b) - mp.mpf(start)
                # int_0^h (y + slope x) e^{-z x} dx, times e^{-z (start - t0)}
                e = mp.exp(-z * h)
                piece = y_start * (1 - e) / z + slope * ((1 - e) / z**2 - h * e / z)
                total += piece * mp.exp(-z * (mp.mpf(start) - mp.mpf(t0)))
            last = max(knots[-1], t0)
            total += values[i, -1] * mp.exp(-z * (mp.mpf(last) - mp.mpf(t0))) / z
            out[i, j] = complex(total)
    return out


def bins_of(sigma, dt, n_pad):
    return sigma + 2j * np.pi * np.arange(n_pad // 2 + 1) / (n_pad * dt)


@pytest.mark.parametrize("interpolation", ["zoh", "foh"])
@pytest.mark.parametrize("n_t, n_pad", [(24, 64), (17, 40), (2, 16)])
def test_held_samples_against_the_held_function(interpolation, n_t, n_pad):
    """F(s) = P_A / s + P_B / s^2 of held samples at the bins s_n = sigma + i w_n of a padded
    period equals the transform of the zero-order hold (steps) or the straight lines
    between the samples, each with its last value held."""
    rng = np.random.default_rng(n_t)
    dt, sigma = 0.05, 0.7
    f = rng.standard_normal((2, 2, n_t)) + 0.5
    damp = np.exp(-sigma * dt * np.arange(n_t))
    factors = _held_factors(interpolation, sigma, dt, n_pad, n_t)
    p_a, p_b = _held_spectra(f, interpolation, damp, factors, n_pad, 1)
    s = bins_of(sigma, dt, n_pad)
    bins = s.size
    p_a = p_a[..., :bins] if p_a.ndim == 3 else p_a[..., None]
    p_b = p_b[..., :bins] if p_b.ndim == 3 else p_b[..., None]
    ours = p_a / s + p_b / s**2
    t = dt * np.arange(n_t)
    for b in range(f.shape[0]):
        if interpolation == "foh":
            knots, values = t, f[b]
        else:  # steps: each value until the next sample, a jump there
            knots = np.repeat(t, 2)[1:]
            values = np.repeat(f[b], 2, axis=1)[:, :-1]
        reference = plain_transform(knots, values, 0.0, s)
        np.testing.assert_allclose(ours[b], reference, rtol=0, atol=1e-12 * np.abs(reference).max())


def test_exact_load_coefficients_against_the_load_itself():
    """An exact load with knots before t0, on samples and between them, a jump on a sample
    and one between: sum_k (A_k / s + B_k / s^2) e^{-s t_k} over the samples' knots plus
    the same over the knots between them equals the transform of the load from t0 on."""
    rng = np.random.default_rng(5)
    dt, n_t, t0 = 0.1, 30, 0.35
    t = t0 + dt * np.arange(n_t)
    knots = np.sort(np.concatenate([[0.1], t[[3, 8, 8, 20]], rng.uniform(t0, t[-1], 6)]))
    knots = np.insert(knots, 5, knots[5])  # a jump between samples too
    values = rng.standard_normal((2, knots.size))
    load = sd.PiecewiseLinear(knots, values)
    f = load.at(t)[None]
    (jumps, turns, off), reading = _force_coefficients(load, f, t, dt, "exact")
    assert reading == "exact" and off is not None
    s = bins_of(0.4, dt, 64)
    phase = np.exp(-np.outer(dt * np.arange(n_t), s))  # (n_t, bins)
    ours = (jumps[0] @ phase) / s + (turns[0] @ phase) / s**2
    times, off_jumps, off_turns = off
    between = np.exp(-np.outer(times, s))
    ours += (off_jumps @ between) / s + (off_turns @ between) / s**2
    reference = plain_transform(knots, values, t0, s)
    np.testing.assert_allclose(ours, reference, rtol=0, atol=1e-12 * np.abs(reference).max())


def test_a_continuous_load_with_its_knots_on_the_samples_reads_as_their_foh():
    t = 0.02 * np.arange(50)
    values = np.random.default_rng(1).standard_normal((3, 50))
    load = sd.PiecewiseLinear(t, values)
    f = load.at(t)[None]
    coefficients, reading = _force_coefficients(load, f, t, 0.02, "exact")
    assert reading == "foh"
    assert coefficients[0] is f and coefficients[1] is None and coefficients[2] is None
    np.testing.assert_array_equal(f[0], values)
