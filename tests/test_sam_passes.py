"""The SAM's lean passes (issue 29): each shortcut against the direct formula it replaces.

- real products of very few rows by `numpy.einsum` in `specdyn._blas.gemm_into`, against numpy's own
  product;
- the rows that carry a force, found from their first samples, against a full look;
- the physical equation of motion for lumped (diagonal) masses, against a dense solve with
  M; and end to end, a lumped-mass solve whose force starts late on one dof against lsim.
"""

import numpy as np
import pytest

import reference as ref
import specdyn as sd
from specdyn._blas import EINSUM_ROW, gemm_into, matmul_new
from specdyn.kernels import acceleration_from_state
from specdyn.sam.spectrum import FIRST_SAMPLES, _carries_force

SHAPES = [(1, 1), (1, 5), (1, EINSUM_ROW), (1, EINSUM_ROW + 1), (2, 3), (3, 3), (4, 4)]


@pytest.mark.parametrize(("rows", "inner"), SHAPES)
@pytest.mark.parametrize("alpha", [1.0, -1.0, 0.3])
def test_real_products_match_numpy(rows, inner, alpha):
    rng = np.random.default_rng(rows * 100 + inner)
    weights = rng.standard_normal((rows, inner))
    x = rng.standard_normal((inner, 3001))
    out = np.full((rows, 3001), np.nan)  # beta = 0: whatever `out` holds is not read
    gemm_into(out, weights, x, alpha=alpha, beta=0.0)
    np.testing.assert_allclose(out, alpha * np.matmul(weights, x), rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize(("rows", "inner"), [(1, 2), (3, 3)])
def test_real_weights_on_complex_spectra_match_numpy(rows, inner):
    # the real view of complex data, as the SAM maps modal spectra to dofs
    rng = np.random.default_rng(7)
    weights = rng.standard_normal((rows, inner))
    x = rng.standard_normal((inner, 513)) + 1j * rng.standard_normal((inner, 513))
    np.testing.assert_allclose(matmul_new(weights, x, complex), weights @ x, rtol=1e-13)


def test_accumulating_products_still_accumulate():
    rng = np.random.default_rng(3)
    weights, x = rng.standard_normal((3, 3)), rng.standard_normal((3, 700))
    out = rng.standard_normal((3, 700))
    expected = out - weights @ x
    gemm_into(out, weights, x, alpha=-1.0)
    np.testing.assert_allclose(out, expected, rtol=1e-13, atol=1e-13)


def test_rows_that_carry_a_force():
    n_t = 5 * FIRST_SAMPLES
    f = np.zeros((2, 5, n_t))  # (dof, case, sample)
    f[0, 1, 0] = 1.0  # at the first sample of one case
    f[2 - 1, 4, n_t - 1] = -2.0  # at the very last sample only
    f_more = np.zeros((4, 3, n_t))
    f_more[1, 0, FIRST_SAMPLES] = 1e-300  # just after the first look, tiny
    f_more[3, 2, 5] = 3.0
    for by_dof in (f, f_more, np.zeros((3, 1, 10)), np.ones((2, 2, 7))):
        np.testing.assert_array_equal(_carries_force(by_dof), np.any(by_dof, axis=(1, 2)))


@pytest.mark.parametrize("lumped", [True, False])
def test_acceleration_from_the_state(lumped):
    rng = np.random.default_rng(11)
    n = 4
    if lumped:
        M = np.diag(rng.uniform(1.0, 3.0, n))
    else:
        L = rng.standard_normal((n, n))
        M = L @ L.T + n * np.eye(n)
    K = 100.0 * (2 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1))
    C = 0.02 * K + 0.1 * M
    system = sd.System(M, C, K)
    f, u, v = (rng.standard_normal((n, 257)) for _ in range(3))
    a = acceleration_from_state(system, f, np.concatenate([u, v]))
    np.testing.assert_allclose(a, np.linalg.solve(M, f - C @ v - K @ u), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("interpolation", ["foh", "zoh"])
def test_lumped_masses_and_a_force_that_starts_late(interpolation):
    # a force on the middle dof only, zero for its first 2 FIRST_SAMPLES samples: the
    # loaded rows come from the full look there, and the acceleration from the lumped form
    M = np.diag([2.0, 0.5, 1.5])
    K = np.array([[300.0, -100, 0], [-100, 200, -100], [0, -100, 100]])
    C = 0.01 * K + 0.2 * M
    n_t = 400
    t = np.arange(n_t) * 0.01
    f = np.zeros((3, n_t))
    f[1, 2 * FIRST_SAMPLES :] = np.sin(7.0 * t[2 * FIRST_SAMPLES :])
    u0, v0 = np.array([0.01, 0.0, -0.02]), np.array([0.0, 0.1, 0.0])
    res = sd.solve(sd.System(M, C, K), t, f, u0, v0, interpolation=interpolation)
    u_ref, v_ref = ref.lsim(M, C, K, t, f, u0, v0, interp=interpolation == "foh")
    a_ref = np.linalg.solve(M, f - C @ v_ref - K @ u_ref)
    for got, want in ((res.u, u_ref), (res.v, v_ref), (res.a, a_ref)):
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-9 * np.abs(want).max())
