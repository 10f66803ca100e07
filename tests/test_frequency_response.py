"""`specdyn.frequency_response.frf_frequencies`: the frequency grid of `specdyn frf`, from
the modes (worked out by hand) or as given, and its checks."""

import re
import warnings

import numpy as np
import pytest
import scipy.linalg
from hypothesis import assume, given
from hypothesis import strategies as st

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


# --- the receptance at an undamped resonance (issue 25, item 8) -------------------------


@pytest.mark.parametrize("n", [1, 2, 3])
def test_frf_at_an_undamped_resonance_is_inf_with_one_warning(n):
    M, K = (
        (np.array([[1.0]]), np.array([[4.0]]))
        if n == 1
        else (np.eye(n), np.diag(np.arange(2.0, n + 2) ** 2))
    )
    system = sd.System(M, np.zeros((n, n)), K)
    resonance = float(np.sqrt(K[0, 0] / M[0, 0]))  # exactly: D(i w) has a zero row
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        H = system.frf([0.5, resonance])
    assert [w.category for w in caught] == [RuntimeWarning]
    assert f"`omega` = {resonance:g} rad/s: an undamped resonance" in str(caught[0].message)
    H = H.reshape(2, n, n)
    # decoupled dofs: only H11 resonates; H12 = 0 and Hjj = 1 / (k_j - w^2 m_j), by hand
    expected = np.diag(1 / (np.diag(K) - resonance**2 * np.diag(M))[1:])
    assert np.isinf(H[1, 0, 0]) and not np.isnan(H).any()
    np.testing.assert_array_equal(H[1, 0, 1:], 0.0)
    np.testing.assert_array_equal(H[1, 1:, 0], 0.0)
    np.testing.assert_allclose(H[1, 1:, 1:], expected, rtol=1e-14, atol=0)
    np.testing.assert_allclose(H[0], np.diag(1 / (np.diag(K) - 0.25 * np.diag(M))), rtol=1e-14)


def test_frf_of_the_brief():
    with pytest.warns(RuntimeWarning, match=r"`omega` = 2 rad/s: an undamped resonance"):
        H = sd.System(np.eye(2), np.zeros((2, 2)), np.diag([4.0, 9.0])).frf(2.0)
    assert np.isinf(H[0, 0]) and H[0, 1] == 0 and H[1, 0] == 0
    assert H[1, 1] == pytest.approx(1 / (9 - 4), rel=1e-15)


def test_frf_at_a_float_resonance_of_a_coupled_system_is_inf():
    M, K = np.diag([1.0, 2.0]), np.array([[300.0, -100.0], [-100.0, 100.0]])
    system = sd.System(M, np.zeros((2, 2)), K)
    omega = np.sqrt(scipy.linalg.eigh(K, M, eigvals_only=True))  # independent of specdyn
    for w in omega:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            H = system.frf(w)
        assert len(caught) == 1 and caught[0].category is RuntimeWarning
        assert np.all(np.isinf(H))  # every mode moves both dofs
    # a hair off the resonance: finite, the inverse of D (no warning)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        H = system.frf(omega[0] * (1 + 1e-6))
    w2 = (omega[0] * (1 + 1e-6)) ** 2
    np.testing.assert_allclose(H, np.linalg.inv(K - w2 * M), rtol=1e-9)


def test_frf_at_a_node_of_the_resonant_mode_is_the_limit():
    """The middle mode of a symmetric chain, [1, 0, -1] / sqrt 2 at omega^2 = 2, does not
    move dof 2: H_22, H_12 and H_23 stay finite, the limit of D(w)^-1 as w -> sqrt 2."""
    K = np.array([[2.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 2.0]])
    system = sd.System(np.eye(3), np.zeros((3, 3)), K)
    with pytest.warns(RuntimeWarning, match="an undamped resonance"):
        H = system.frf(np.sqrt(2.0))
    infinite = np.array([[1, 0, 1], [0, 0, 0], [1, 0, 1]], dtype=bool)
    assert np.all(np.isinf(H[infinite])) and np.all(np.isfinite(H[~infinite]))
    # the limit from both sides: D^-1 at omega^2 = 2 (1 +- 1e-7), averaged (the pole cancels)
    near = [np.linalg.inv(K - 2 * (1 + e) * np.eye(3)) for e in (1e-7, -1e-7)]
    limit = (near[0] + near[1]) / 2
    np.testing.assert_allclose(H[~infinite].real, limit[~infinite], rtol=0, atol=1e-6)
    assert H[1, 1] == pytest.approx(0.0, abs=1e-12) and H[0, 1] == pytest.approx(-0.5)


def test_frf_at_a_repeated_frequency_uses_the_groups_projector():
    # omega^2 = 4 twice (dofs 1 and 2 in any basis of that plane), 9 once (dof 3)
    rotation = np.array([[0.6, -0.8, 0.0], [0.8, 0.6, 0.0], [0.0, 0.0, 1.0]])
    K = rotation @ np.diag([4.0, 4.0, 9.0]) @ rotation.T
    system = sd.System(np.eye(3), np.zeros((3, 3)), K)
    with pytest.warns(RuntimeWarning, match="an undamped resonance"):
        H = system.frf(2.0)
    # the plane's projector is diag(1, 1, 0) whatever basis eigh picks in it (its single
    # modes' phi phi^T have 1-2 entries): H12 = (R R^T)_12 / (4 - w^2) = 0 in the limit
    assert np.isinf(H[0, 0]) and np.isinf(H[1, 1])
    np.testing.assert_allclose([H[0, 1], H[1, 0]], 0.0, atol=1e-14)
    np.testing.assert_allclose(H[:2, 2], 0.0, atol=1e-14)
    np.testing.assert_allclose(H[2, :2], 0.0, atol=1e-14)
    assert H[2, 2].real == pytest.approx(1 / 5, rel=1e-13)


@given(
    n=st.integers(1, 4),
    seed=st.integers(0, 2**32 - 1),
    mode=st.integers(0, 3),
    where=st.floats(0.05, 0.95),
)
def test_undamped_frf_is_the_modal_sum_or_inf_at_a_resonance(n, seed, mode, where):
    """Random undamped systems: at a natural frequency (scipy's eigh, not specdyn's) every
    entry that the mode moves is inf with one warning; between two natural frequencies
    H equals the modal sum written here, to 1e-12 of its size."""
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    M = np.diag(rng.uniform(0.5, 2.0, n))
    K = A @ A.T + n * np.eye(n)
    system = sd.System(M, np.zeros((n, n)), K)
    lam, phi = scipy.linalg.eigh(K, M)
    assume(np.min(np.diff(lam), initial=np.inf) > 1e-6 * lam.max())
    k = mode % n
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        H = np.reshape(system.frf(np.sqrt(lam[k])), (n, n))
    assert len(caught) == 1 and caught[0].category is RuntimeWarning
    moved = np.abs(np.outer(phi[:, k], phi[:, k])) > 1e-9 * np.abs(phi[:, k]).max() ** 2
    assert np.all(np.isinf(H[moved])) and np.all(np.isfinite(H[~moved]))
    # between resonances (or above the highest): the modal sum
    edges = np.r_[0.0, lam, 2 * lam[-1]]
    w2 = edges[k] + where * (edges[k + 1] - edges[k])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        H = np.reshape(system.frf(np.sqrt(w2)), (n, n))
    modal = (phi / (lam - w2)) @ phi.T
    np.testing.assert_allclose(H.real, modal, rtol=0, atol=1e-12 * np.abs(modal).max())
    assert not np.any(H.imag)
