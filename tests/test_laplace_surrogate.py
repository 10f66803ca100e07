"""The surrogate of a system with non-rational memory terms (`specdyn.sam.laplace.surrogate`):
rational, the same M and the same static stiffness D(0), each fitted term's high-frequency
part taken by a dashpot and Maxwell branches.

References: D(s) = s^2 M + s C + K + sum_j g_j(s) K_j and D(0) written out here from the
terms' formulas (Maxwell s tau / (1 + s tau), Fractional (s tau)^alpha, the user's g).
"""

import numpy as np
import pytest

import specdyn as sd
from specdyn.sam.laplace.surrogate import surrogate

M = np.diag([2.0, 1.0, 1.5])
C = np.diag([0.4, 0.0, 0.1])
K = 400.0 * np.array([[2.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 1.0]])
K1 = 150.0 * np.array([[1.0, -1.0, 0.0], [-1.0, 1.0, 0.0], [0.0, 0.0, 0.0]])
K2 = np.diag([0.0, 0.0, 90.0])
K3 = 60.0 * np.eye(3)
DT = 0.01


def by_hand(s, mass, damping, stiffness, terms):
    """D(s) (bins, n, n) from M, C, K and (g, K_j) pairs, written out."""
    return np.array(
        [z * z * mass + z * damping + stiffness + sum(g(z) * Kj for g, Kj in terms) for z in s]
    )


def alias_band_frequencies():
    """s = i w on the alias bands, w from 1/2 to 16 times the sampling frequency."""
    return 1j * (2 * np.pi / DT) * np.geomspace(0.5, 16.0, 60)


def test_the_surrogate_is_rational_with_the_same_mass_and_static_stiffness():
    """Each non-rational term becomes its static share g(0) K_j plus rational terms; the
    system's own rational (Maxwell) term stays, first; D_s(0) = D(0)."""
    maxwell = sd.Maxwell(K1, 0.05)
    system = sd.System(
        M,
        C,
        K,
        memory=[
            sd.Fractional(K2, 0.02, 0.5),
            maxwell,
            sd.FrequencyDependent(K3, lambda s: 2.0 + np.sqrt(s * 0.01), 2.0),
        ],
    )
    base = surrogate(system, DT)
    assert all(term.rational for term in base.memory)
    assert base.memory[0] is maxwell
    np.testing.assert_array_equal(base.M, M)
    static = K + 0.0 * K2 + 0.0 * K1 + 2.0 * K3  # g(0): 0, 0 and the g0 given
    np.testing.assert_allclose(base.K, static, rtol=1e-15)
    np.testing.assert_allclose(
        base.dynamic_stiffness(np.array([0.0j]))[0], static, rtol=0, atol=1e-12
    )
    assert surrogate(system, DT) is base  # kept with the system's plans


def test_a_dashpot_and_a_maxwell_term_given_as_g_are_fitted_exactly():
    """g = c s + k s tau / (1 + s tau) as a general g: the surrogate takes all of it, so
    D_s equals D at every s, on the alias bands and below them."""
    c, k, tau = 0.3, 2.5, 0.004

    def g(s):
        return c * s + k * s * tau / (1 + s * tau)

    system = sd.System(M, C, K, memory=[sd.FrequencyDependent(K1, g, 0.0)])
    base = surrogate(system, DT)
    s = np.concatenate([alias_band_frequencies(), 1j * np.geomspace(0.1, 300.0, 20), [0.5 + 3j]])
    exact = by_hand(s, M, C, K, [(g, K1)])
    ours = base.dynamic_stiffness(s)
    assert np.abs(ours - exact).max() <= 1e-9 * np.abs(exact).max()


@pytest.mark.parametrize("alpha", [0.3, 0.5, 0.8])
def test_a_fractional_term_is_fitted_on_the_alias_bands(alpha):
    """(s tau)^alpha has no rational form; on the alias bands the surrogate's terms come
    within 2 % of g - g(0) (in the mean square), where g(0) alone would leave all of it."""
    tau = 0.02
    system = sd.System(M, C, K, memory=[sd.Fractional(K2, tau, alpha)])
    base = surrogate(system, DT)
    assert len(base.memory) >= 1  # branches were fitted
    s = alias_band_frequencies()
    exact = by_hand(s, M, C, K, [(lambda z: (z * tau) ** alpha, K2)])
    remainder = np.abs(base.dynamic_stiffness(s) - exact)[:, 2, 2]
    whole = np.abs((s * tau) ** alpha) * K2[2, 2]
    assert np.linalg.norm(remainder) <= 0.02 * np.linalg.norm(whole)


def test_a_wrong_g0_is_refused_naming_the_term():
    term = sd.FrequencyDependent(K3, lambda s: 1.0 + np.sqrt(s * 0.01), 0.0)
    system = sd.System(M, C, K, memory=[sd.Maxwell(K1, 0.05), term])
    with pytest.raises(ValueError, match=r"`memory\[1\]`: `FrequencyDependent: g0` = 0"):
        surrogate(system, DT)
