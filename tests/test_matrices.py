"""The matrices of a model (`specdyn.matrices`): lumped masses, the checks of sparse M, K."""

import functools
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import specdyn as sd
from reference import lsim, sdof_step
from systems import SHEAR_MASSES as MASSES
from systems import shear_stiffness_by_hand as stiffness_by_hand


def test_a_lumped_mass_vector_is_the_diagonal_mass_matrix():
    lumped = sd.System(MASSES, np.zeros((3, 3)), stiffness_by_hand())
    np.testing.assert_array_equal(lumped.M, np.diag(MASSES))


def test_truncated_system_refuses_an_indefinite_stiffness():
    import scipy.sparse

    K = scipy.sparse.diags([1.0, -1.0, 4.0])
    with pytest.raises(ValueError, match="`K` is not positive semi-definite"):
        sd.System(scipy.sparse.eye(3), scipy.sparse.csr_matrix((3, 3)), K, n_modes=2)


# --- matrices at the edges of float64 (were silent wrong answers: issue 25, item 8) ---

M2 = np.diag([1.0, 2.0])
K2 = np.array([[3.0, -1.0], [-1.0, 1.0]])
C2 = 0.05 * K2 + 0.02 * M2


@pytest.mark.parametrize(
    "scale_m, scale_k, message",
    [
        (1e-300, 1.0, r"`M` has entries of size 2e-300, outside float64's safe range"),
        (
            1e-80,
            1.0,
            r"`M` and `K` differ in scale by too much: omega\^2 ~ max\|K\| / max\|M\| = 1\.5e\+80",
        ),
        (1.0, 1e200, r"`K` has entries of size 3e\+200"),
        (1.0, 1e-20, r"`M` and `K` differ in scale by too much"),
    ],
)
def test_scale_beyond_float64_refused(scale_m, scale_k, message):
    # M * 1e-300 solved to all-NaN with overflow warnings on main
    with pytest.raises(ValueError, match=message):
        sd.System(M2 * scale_m, 0 * M2, K2 * scale_k)
    sparse = pytest.importorskip("scipy.sparse")
    with pytest.raises(ValueError, match=message):
        sd.System(
            sparse.csr_matrix(M2 * scale_m),
            sparse.csr_matrix(0 * M2),
            sparse.csr_matrix(K2 * scale_k),
            modes=1,
        )


def test_a_huge_damping_rate_refused_a_tiny_one_kept():
    message = r"\(max\|C\| / max\|M\|\)\^2 = 1e\+60 \(1/s\^2\), outside .* \(at most 1e\+50\)"
    with pytest.raises(ValueError, match=message):
        sd.System(1.0, 1e30, 1.0)
    # a damping far below the rest is nearly none: kept, and the undamped closed form
    t = np.arange(64) * 0.1
    u = sd.solve(sd.System(1.0, 1e-200, 4.0), t, np.ones(64)).u[0]
    np.testing.assert_allclose(u, sdof_step(1.0, 0.0, 4.0, 1.0, t), rtol=0, atol=1e-12)


@functools.cache
def unscaled_problem():
    t = np.arange(48) * 0.1
    f = np.vstack([np.sin(t), np.cos(2 * t)])
    u0 = np.array([0.1, 0.0])
    reference, _ = lsim(M2, C2, K2, t, f, u0, np.zeros(2))
    newmark = sd.solve(sd.System(M2, C2, K2), t, f, u0, method="newmark").u
    return t, f, u0, reference, newmark


@given(mass=st.floats(-110.0, 110.0), rate=st.floats(-10.0, 27.0))
def test_scaled_systems_exact_or_refused(mass, rate):
    """(s M, s a C, s a^2 K) under s a^2 f on t / a has the displacements of (M, C, K): every
    exact method equals lsim of the unscaled system, Newmark its own unscaled run; or the
    scale is refused at construction."""
    s, a = 10.0**mass, 10.0**rate
    t, f, u0, reference, unscaled = unscaled_problem()
    try:
        system = sd.System(M2 * s, C2 * (s * a), K2 * (s * a * a))
    except ValueError as exc:
        assert "outside float64's safe range" in str(exc)
        within = (1e-100 <= x <= 1e100 for x in (2 * s, 3 * s * a * a))
        assert not (all(within) and 0.17 * s * a <= 1e100 and 1e-16 <= 1.5 * a * a <= 1e50)
        return
    peak = np.abs(reference).max()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow on the way
        for method in ("sam", "modal", "statespace"):
            u = sd.solve(system, t / a, f * (s * a * a), u0, method=method).u
            np.testing.assert_allclose(u, reference, rtol=0, atol=1e-9 * peak, err_msg=method)
        newmark = sd.solve(system, t / a, f * (s * a * a), u0, method="newmark").u
    np.testing.assert_allclose(newmark, unscaled, rtol=0, atol=1e-9 * peak)
