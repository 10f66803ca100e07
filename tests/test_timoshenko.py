"""The Timoshenko member's clamped-end count J0 against the roots of the clamped-clamped
frequency equation from the transfer matrix of the beam's equations (scipy's expm), and the
Rayleigh bound the count cuts the member by."""

import numpy as np
import pytest
import scipy.linalg
import scipy.optimize

from specdyn.timoshenko import TimoshenkoBeam

#: A slender steel-like member of an outside fuzz (frames2/f0122: 2 m x 3 m), whose count
#: took seconds per call; and a stocky one whose shear cut-off sqrt(kGA / rho I) lies low.
SLENDER = dict(E=70e9, G=26.9e9, A=0.02, I=8e-6, rho=7850.0, L=np.sqrt(13.0), shear_factor=0.9)
STOCKY = dict(E=1.0, G=0.4, A=1.0, I=0.05, rho=1.0, L=1.0, shear_factor=0.85)


def clamped_determinant(p, w):
    """det of the (w, psi) <- (Q, M) block of the transfer matrix over the length, from
    kGA (w'' - psi') = rho A s^2 w and EI psi'' + kGA (w' - psi) = rho I s^2 psi, s = i w:
    zero at a clamped-clamped bending frequency."""
    kga, ei = p["shear_factor"] * p["G"] * p["A"], p["E"] * p["I"]
    s2 = -w * w
    A = np.zeros((4, 4))  # y = (w, psi, Q, M)
    A[0, 1], A[0, 2] = 1.0, 1.0 / kga  # w' = psi + Q / kGA
    A[1, 3] = 1.0 / ei  # psi' = M / EI
    A[2, 0] = p["rho"] * p["A"] * s2  # Q' = rho A s^2 w
    A[3, 1], A[3, 2] = p["rho"] * p["I"] * s2, -1.0  # M' = rho I s^2 psi - Q
    Phi = scipy.linalg.expm(A * p["L"])
    return float(np.linalg.det(Phi[:2, 2:]))


def clamped_roots(p, top, points):
    grid = np.linspace(top * 1e-4, top, points)
    d = np.array([clamped_determinant(p, w) for w in grid])
    where = np.flatnonzero(np.sign(d[1:]) != np.sign(d[:-1]))
    return np.array(
        [
            scipy.optimize.brentq(lambda w: clamped_determinant(p, w), grid[i], grid[i + 1])
            for i in where
        ]
    )


@pytest.mark.parametrize(("p", "top"), [(SLENDER, 3000.0), (STOCKY, 12.0)])
def test_clamped_count_steps_at_each_clamped_frequency(p, top):
    beam = TimoshenkoBeam(**p)
    roots = clamped_roots(p, top, 600)
    assert roots.size >= 5
    axial = beam.rod.clamped_count
    below = roots * (1 - 1e-5)
    above = roots * (1 + 1e-5)
    order = np.arange(roots.size)
    np.testing.assert_array_equal(beam.clamped_count(below) - axial(below), order)
    np.testing.assert_array_equal(beam.clamped_count(above) - axial(above), order + 1)


@pytest.mark.parametrize("p", [SLENDER, STOCKY])
def test_piece_bound_is_a_lower_bound_of_the_first_clamped_frequency(p):
    for share in (1.0, 0.5, 0.1, 0.02):
        piece = dict(p, L=p["L"] * share)
        first = clamped_roots(
            piece, 6 * np.sqrt(TimoshenkoBeam(**piece).piece_bound(piece["L"])), 400
        )
        bound = TimoshenkoBeam(**p).piece_bound(piece["L"])
        assert 0 < bound <= first[0] ** 2


def test_piece_bound_without_shear_flexibility_is_rayleigh_pinned():
    """For kGA -> inf the bound tends to the pinned-pinned first frequency squared of a
    Rayleigh beam (rotary inertia, no shear), EI k^4 / (rho A + rho I k^2), k = pi / l:
    below the clamped one."""
    p = dict(SLENDER, G=SLENDER["G"] * 1e9)
    beam = TimoshenkoBeam(**p)
    for length in (p["L"], 0.3, 0.01):
        k = np.pi / length
        pinned = p["E"] * p["I"] * k**4 / (p["rho"] * p["A"] + p["rho"] * p["I"] * k**2)
        assert beam.piece_bound(length) == pytest.approx(pinned, rel=1e-6)
