"""The explicit shape rules of `frf` and `response_spectrum` (`squeeze`): squeezed by
default as documented, and never squeezed with ``squeeze=False``; the numbers against an
independent inverse and against the squeezed result."""

import numpy as np
import pytest

import specdyn as sd


def reference_receptance(M, C, K, w):
    return np.stack([np.linalg.inv(K + 1j * x * C - x**2 * M) for x in np.atleast_1d(w)])


@pytest.mark.parametrize("n", [1, 3])
@pytest.mark.parametrize("omega", [2.5, [0.5, 2.5, 7.0]])
def test_frf_shapes_by_squeeze(n, omega):
    rng = np.random.default_rng(n)
    A = rng.standard_normal((n, n))
    M, K = np.eye(n) + 0.1 * A @ A.T, np.diag(rng.uniform(1.0, 40.0, n))
    C = 0.05 * K
    system = sd.System(M, C, K)
    expected = reference_receptance(M, C, K, omega)  # (k, n, n)
    full = system.frf(omega, squeeze=False)
    assert full.shape == expected.shape
    np.testing.assert_allclose(full, expected, rtol=1e-12)
    squeezed = system.frf(omega)
    want = expected
    if n == 1:
        want = want[:, 0, 0]
    if np.ndim(omega) == 0:
        want = want[0]
    assert np.shape(squeezed) == want.shape
    np.testing.assert_allclose(squeezed, want, rtol=1e-12)


def test_frf_at_an_undamped_resonance_keeps_its_shape_unsqueezed():
    system = sd.System(np.eye(2), np.zeros((2, 2)), np.diag([4.0, 9.0]))
    with pytest.warns(RuntimeWarning, match="undamped resonance"):
        H = system.frf(2.0, squeeze=False)
    assert H.shape == (1, 2, 2)
    assert np.isinf(H[0, 0, 0]) and H[0, 1, 1] == pytest.approx(1 / (9.0 - 4.0))


def oscillator_peak(T, zeta, t, ag):
    """|u| peak of u'' + 2 zeta w u' + w^2 u = -ag, ag straight between samples, on a grid
    64 times finer by scipy's lsim (exact for straight lines)."""
    import scipy.signal

    w = 2 * np.pi / T
    fine = np.linspace(t[0], t[-1], 64 * (t.size - 1) + 1)
    system = scipy.signal.lti([[0, 1], [-(w**2), -2 * zeta * w]], [[0], [-1]], [[1, 0]], [[0]])
    _, u, _ = scipy.signal.lsim(system, np.interp(fine, t, ag), fine)
    return np.abs(u).max()


def test_response_spectrum_shapes_by_squeeze():
    t = np.arange(400) * 0.01
    ag = np.sin(3.0 * t) * np.exp(-0.3 * t)
    periods = [0.4, 1.1]
    one = sd.response_spectrum(t, ag, periods, 0.05)
    kept = sd.response_spectrum(t, ag, periods, 0.05, squeeze=False)
    several = sd.response_spectrum(t, ag, periods, [0.02, 0.05])
    assert one.sd.shape == (2,) and kept.sd.shape == (1, 2) and several.sd.shape == (2, 2)
    np.testing.assert_array_equal(kept.sd[0], one.sd)
    np.testing.assert_array_equal(several.sd[1], one.sd)
    for T, value in zip(periods, one.sd):
        assert value == pytest.approx(oscillator_peak(T, 0.05, t, ag), rel=1e-4)
    pair = (ag, 0.5 * np.cos(2.0 * t))
    rotated = sd.response_spectrum(t, pair, periods, 0.05, rotd=(50, 100))
    rotated_kept = sd.response_spectrum(t, pair, periods, 0.05, rotd=(50, 100), squeeze=False)
    assert rotated.sd_angles.shape == (180, 2) and rotated_kept.sd_angles.shape == (180, 1, 2)
    np.testing.assert_array_equal(rotated_kept.rotd(100).psa[0], rotated.rotd(100).psa)
