"""Damping from damping ratios (`specdyn.damping`): Rayleigh damping from two modes' ratios,
with mode numbers and a truncation, and the old keyword's deprecation path.

References: the generalised eigenproblem by `scipy.linalg.eigh` through the system's own
frequencies, and zeta = alpha / (2 w) + beta w / 2 written out.
"""

import numpy as np
import pytest

import specdyn as sd
from systems import SHEAR_MASSES as MASSES
from systems import shear_stiffness_by_hand as stiffness_by_hand


def test_rayleigh_damping_from_mode_ratios():
    system = sd.System.rayleigh_from_mode_ratios(MASSES, stiffness_by_hand(), (1, 3), (0.05, 0.02))
    zeta = system.damping_ratios
    assert zeta[0] == pytest.approx(0.05, rel=1e-10) and zeta[2] == pytest.approx(0.02, rel=1e-10)
    alpha, beta = system.rayleigh_coefficients
    np.testing.assert_allclose(system.C, alpha * np.diag(MASSES) + beta * stiffness_by_hand())
    w = system.natural_frequencies
    np.testing.assert_allclose(zeta, alpha / (2 * w) + beta * w / 2, rtol=1e-10)
    with pytest.raises(ValueError, match=r"`mode_numbers` must be two mode numbers from 1 to 3"):
        sd.System.rayleigh_from_mode_ratios(MASSES, stiffness_by_hand(), (1, 4), (0.05, 0.05))


def test_mode_numbers_and_a_truncation_together():
    """The issue's call that could not be made: mode numbers and a count of modes kept."""
    K = stiffness_by_hand()
    full = sd.System.rayleigh_from_mode_ratios(MASSES, K, mode_numbers=(1, 3), ratios=(0.05, 0.05))
    kept = sd.System.rayleigh_from_mode_ratios(
        MASSES, K, mode_numbers=(1, 3), ratios=(0.05, 0.05), n_modes=3
    )
    np.testing.assert_allclose(kept.rayleigh_coefficients, full.rayleigh_coefficients, rtol=1e-10)
    with pytest.warns(FutureWarning, match="`modes=` is now called `mode_numbers=`"):
        old = sd.System.rayleigh_from_mode_ratios(MASSES, K, modes=(1, 3), ratios=(0.05, 0.05))
    assert old.rayleigh_coefficients == full.rayleigh_coefficients
    with pytest.warns(FutureWarning, match="`modes=` is now called `n_modes=`"):
        assert sd.System(np.diag(MASSES), 0 * K, K, modes=2).modes.omega.size == 2
