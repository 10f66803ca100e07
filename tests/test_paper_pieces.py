"""The paper's own formulas, each against a direct computation."""

import numpy as np
import pytest

from specdyn.sam.formulas import geometric_dft, transient_constants

N, DT = 64, 0.05
LAMBDAS = np.array([-0.3 + 12.0j, -2.0 + 5.0j, 0.0 + 3.1j, -0.01 + 2 * np.pi * 4 / (N * DT) * 1j])


def full_bins():
    n = np.arange(N)
    n = np.where(n > N // 2, n - N, n)  # signed frequencies of the FFT
    return 2 * np.pi * n / (N * DT)


def test_sum_of_x_over_all_bins_is_n():
    # Eq. (60): Xbar_k = sum_n X_kn = N exactly
    x = geometric_dft(LAMBDAS, full_bins(), DT, N)
    np.testing.assert_allclose(x.sum(axis=1), N, rtol=1e-12)


def test_closed_form_dft_equals_fft_of_sampled_exponential():
    # Eq. (45)-(46): H_n = a X_n + a* Y_n is the DFT of x_h(t_r) = a e^{lam t_r} + c.c.
    a = np.array([0.3 - 0.1j, 1.0 + 2.0j, -0.5j, 0.2 + 0.0j])
    w = full_bins()
    x = geometric_dft(LAMBDAS, w, DT, N)
    y = geometric_dft(np.conj(LAMBDAS), w, DT, N)
    h = a[:, None] * x + np.conj(a)[:, None] * y
    t = np.arange(N) * DT
    sampled = 2 * (a[:, None] * np.exp(LAMBDAS[:, None] * t)).real
    np.testing.assert_allclose(h, np.fft.fft(sampled, axis=1), rtol=0, atol=1e-11 * N)


def test_undamped_mode_on_a_bin_gives_n_not_nan():
    lam = np.array([2j * np.pi * 3 / (N * DT)])
    x = geometric_dft(lam, full_bins(), DT, N)
    assert np.all(np.isfinite(x))
    np.testing.assert_allclose(x[0, 3], N, rtol=1e-12)
    np.testing.assert_allclose(np.delete(x[0], 3), 0, atol=1e-9)


@pytest.mark.parametrize("lam", LAMBDAS[:3])
def test_eq58_constants_equal_the_direct_formula(lam):
    # a + a* = dx and lam a + lam* a* = dv  (eq. 23) solved directly
    dx, dv = 0.7, -1.3
    direct = np.linalg.solve(np.array([[1, 1], [lam, np.conj(lam)]]), np.array([dx, dv]))
    x_bar = geometric_dft(np.array([lam]), full_bins(), DT, N).sum(axis=1)[0]
    d, v = N * dx, N * dv
    # the paper's eq. (58)-(60) as printed
    paper = 0.5j * (np.conj(lam) * d - v) / (lam.imag * x_bar)
    a1, a2 = transient_constants(np.array([lam]), np.array([np.conj(lam)]), d, v, x_bar)
    np.testing.assert_allclose([a1[0], a2[0]], direct, rtol=1e-12)
    np.testing.assert_allclose(paper, direct[0], rtol=1e-12)


def test_constants_for_two_real_values_meet_the_initial_conditions():
    lam1, lam2 = np.array([-0.5]), np.array([-7.0])
    a1, a2 = transient_constants(lam1, lam2, N * 0.3, N * 2.0, float(N))
    np.testing.assert_allclose(a1 + a2, 0.3, rtol=1e-14)
    np.testing.assert_allclose(lam1 * a1 + lam2 * a2, 2.0, rtol=1e-14)
