"""Damping from damping ratios (`specdyn.damping`): Rayleigh damping from two modes' ratios,
with mode numbers and a truncation, and the old keyword's deprecation path.

References: the generalised eigenproblem by `scipy.linalg.eigh` through the system's own
frequencies, and zeta = alpha / (2 w) + beta w / 2 written out.
"""

import re

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given
from hypothesis import strategies as st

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


# --- damping ratios given in percent (were silent wrong answers: issue 25, item 6) ----

M2 = np.diag([1.0, 2.0])
K2 = np.array([[3.0, -1.0], [-1.0, 1.0]])
M3 = np.diag([2.0, 1.5, 1.0])
K3 = 100.0 * np.array([[2.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 1.0]])

PERCENT = r"damping ratio 5 > 1: give 0\.05 for 5 %"


@pytest.mark.parametrize(
    "build, name",
    [
        (lambda **kw: sd.System.shear_building([1e5, 1e5], [2e8, 1e8], damping=5, **kw), "damping"),
        (lambda **kw: sd.System.modal_damping(M3, K3, [0.05, 5, 0.02], **kw), "zetas"),
        (lambda **kw: sd.System.modal_damping(M3, K3, 5, **kw), "zetas"),
        (
            lambda **kw: sd.System.rayleigh_from_ratios(M3, K3, (5.0, 5), (20.0, 0.05), **kw),
            "first",
        ),
        (
            lambda **kw: sd.System.rayleigh_from_ratios(M3, K3, (5.0, 0.02), (20.0, 5), **kw),
            "second",
        ),
        (
            lambda **kw: sd.System.rayleigh_from_mode_ratios(M3, K3, (1, 3), (0.05, 5), **kw),
            "ratios",
        ),
    ],
)
def test_percent_refused_and_overdamped_on_request(build, name):
    with pytest.raises(ValueError, match=rf"`{name}`: {PERCENT} \(or overdamped=True"):
        build()
    system = build(overdamped=True)
    assert np.nanmax(system.damping_ratios) > 1  # over-critical, as asked


def test_overdamped_modal_ratios_are_those_asked():
    system = sd.System.modal_damping(M3, K3, [2.0, 0.5, 1.5], overdamped=True)
    # by hand: the state matrix of the 3 dof, its eigenvalues per mode
    # -zeta w +- w sqrt(zeta^2 - 1) (two negative reals for zeta > 1)
    w = np.sqrt(scipy.linalg.eigh(K3, M3, eigvals_only=True))
    A = np.block(
        [[np.zeros((3, 3)), np.eye(3)], [-np.linalg.solve(M3, K3), -np.linalg.solve(M3, system.C)]]
    )
    got = np.sort_complex(scipy.linalg.eigvals(A))
    zeta = np.array([2.0, 0.5, 1.5])
    roots = np.sqrt((zeta**2 - 1).astype(complex))
    expected = np.sort_complex(np.concatenate([w * (-zeta + roots), w * (-zeta - roots)]))
    np.testing.assert_allclose(got, expected, rtol=1e-10, atol=1e-10 * w.max())


@given(zeta=st.floats(0.0, 200.0), overdamped=st.booleans())
def test_ratios_are_exact_or_refused(zeta, overdamped):
    """Any ratio: the system has it in every mode (by hand: phi^T C phi / (2 w)), or a
    ratio above 1 without `overdamped` is refused naming it and its fraction."""
    try:
        system = sd.System.shear_building(
            [2e4, 2e4, 1.5e4], [4e7, 3e7, 2e7], zeta, overdamped=overdamped
        )
    except ValueError as exc:
        assert zeta > 1 and not overdamped
        # the ratio shown exactly (enough digits), and its hundredth as the hint
        found = re.search(r"damping ratio (\S+) > 1: give (\S+) for (\S+) %", str(exc))
        assert found is not None, str(exc)
        assert float(found[1]) == zeta == float(found[3])
        assert float(found[2]) == pytest.approx(zeta / 100, rel=1e-5)
        return
    m = np.diag([2e4, 2e4, 1.5e4])
    w2, phi = scipy.linalg.eigh(system.K, m)
    ratios = np.diag(phi.T @ system.C @ phi) / (2 * np.sqrt(w2))
    np.testing.assert_allclose(ratios, zeta, rtol=1e-9, atol=1e-12)


def test_negative_ratio_refused():
    with pytest.raises(ValueError, match=r"`zetas` must be non-negative damping ratios"):
        sd.System.modal_damping(M3, K3, [0.05, -0.01, 0.05])
    with pytest.raises(ValueError, match=r"`overdamped` must be True or False; got 'yes'"):
        sd.System.modal_damping(M3, K3, 0.05, overdamped="yes")


# --- booleans are not damping ratios ----------------------------------------------------

M2_BUILDING = ([2e4, 2e4], [4e7, 3e7])


@pytest.mark.parametrize(
    "build, name",
    [
        (lambda z: sd.response_spectrum(np.arange(64) * 0.01, np.ones(64), [0.5], z), "damping"),
        (lambda z: sd.System.shear_building(*M2_BUILDING, z), "damping"),
        (lambda z: sd.System.modal_damping(M2, K2, z), "zetas"),
        (lambda z: sd.System.modal_damping(M2, K2, [0.05, z]), "zetas"),
        (lambda z: sd.System.rayleigh_from_ratios(M2, K2, (1.0, z), (2.0, 0.05)), "first"),
        (lambda z: sd.System.rayleigh_from_mode_ratios(M2, K2, (1, 2), (z, 0.05)), "ratios"),
    ],
)
@pytest.mark.parametrize("flag", [True, np.bool_(True), False])
def test_a_boolean_is_not_a_damping_ratio(build, name, flag):
    with pytest.raises(
        TypeError, match=rf"`{name}[^`]*` must be damping ratios \(numbers\); got a boolean"
    ):
        build(flag)
    build(1.0 if flag else 0.0)  # the number it would have meant is accepted
