"""`specdyn.frequency_response.frf_frequencies`: the frequency grid of `specdyn frf`, from
the modes (worked out by hand) or as given, and its checks."""

import re

import numpy as np
import pytest
import scipy.linalg

import specdyn as sd
from specdyn.frequency_response import frf_frequencies


def test_the_default_range_is_from_the_modes():
    # two dofs: the natural frequencies from the generalised eigenproblem K x = w^2 M x
    M = np.diag([2.0, 1.0])
    K = np.array([[600.0, -200.0], [-200.0, 200.0]])
    system = sd.System(M, 0.01 * K, K)
    omega = np.sqrt(scipy.linalg.eigh(K, M, eigvals_only=True))
    hz = frf_frequencies(system, points=50)
    assert hz.shape == (50,)
    low, high = omega[0] / (2 * np.pi) / 10, 2 * omega[1] / (2 * np.pi)
    np.testing.assert_allclose(hz[[0, -1]], [low, high], rtol=1e-12)
    ratios = hz[1:] / hz[:-1]  # log-spaced: one ratio
    np.testing.assert_allclose(ratios, ratios[0], rtol=1e-12)


def test_a_given_end_replaces_the_default_one():
    system = sd.System([[1.0]], [[0.1]], [[(2 * np.pi) ** 2]])  # 1 Hz
    np.testing.assert_allclose(frf_frequencies(system, fmin=0.5, points=2), [0.5, 2.0])
    np.testing.assert_allclose(frf_frequencies(system, fmax=3.0, points=2), [0.1, 3.0])
    np.testing.assert_allclose(frf_frequencies(system, 1.0, 10.0, 3), [1.0, np.sqrt(10), 10.0])


def test_without_an_elastic_mode_the_range_is_a_hundredth_to_a_hundred_hz():
    system = sd.System([[1.0]], [[0.0]], [[0.0]])  # a free mass
    np.testing.assert_allclose(frf_frequencies(system, points=5), np.logspace(-2, 2, 5))


@pytest.mark.parametrize(
    ("fmin", "fmax", "points", "message"),
    [
        (5.0, 1.0, 10, "`fmin`/`fmax`: need 0 < fmin < fmax; got 5.0 and 1.0"),
        (0.0, 1.0, 10, "`fmin`/`fmax`: need 0 < fmin < fmax; got 0.0 and 1.0"),
        (1.0, np.inf, 10, "`fmin`/`fmax`: need 0 < fmin < fmax; got 1.0 and inf"),
        (np.nan, 1.0, 10, "`fmin`/`fmax`: need 0 < fmin < fmax; got nan and 1.0"),
        (1.0, 2.0, 1, "`points`: need at least 2; got 1"),
    ],
)
def test_bad_arguments_are_refused(fmin, fmax, points, message):
    system = sd.System([[1.0]], [[0.1]], [[1.0]])
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        frf_frequencies(system, fmin, fmax, points)
