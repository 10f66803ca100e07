"""D(s), the surrogate's D_s(s) and G(s) = D(s)^-1 - D_s(s)^-1 (`specdyn.sam.laplace.stiffness`),
and the load B(s) they act on, against matrices built and inverted here (`numpy.linalg.inv`)
from M, C, K and the terms' formulas.
"""

import numpy as np
import pytest

import specdyn as sd
from specdyn.sam.laplace.stiffness import _Model
from specdyn.sam.laplace.surrogate import surrogate

M = np.diag([2.0, 1.0, 1.5])
C = np.diag([0.4, 0.0, 0.1])
K = 400.0 * np.array([[2.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 1.0]])
K1 = 150.0 * np.array([[1.0, -1.0, 0.0], [-1.0, 1.0, 0.0], [0.0, 0.0, 0.0]])
K2 = np.diag([0.0, 0.0, 90.0])
GYRO = np.array([[0.0, 3.0, 0.0], [-3.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
TAU, ALPHA, DT = 0.02, 0.5, 0.01


def system_of(damping):
    return sd.System(M, damping, K, memory=[sd.Maxwell(K1, 0.05), sd.Fractional(K2, TAU, ALPHA)])


def by_hand(s, mass, damping, stiffness, terms):
    """D(s) (bins, n, n) from M, C, K and (g, K_j) pairs, written out."""
    return np.array(
        [z * z * mass + z * damping + stiffness + sum(g(z) * Kj for g, Kj in terms) for z in s]
    )


def system_by_hand(s, damping):
    maxwell = (lambda z: z * 0.05 / (1 + z * 0.05), K1)
    fractional = (lambda z: (z * TAU) ** ALPHA, K2)
    return by_hand(s, M, damping, K, [maxwell, fractional])


def surrogate_by_hand(s, base):
    terms = [(term.g, term.stiffness) for term in base.memory]
    return by_hand(s, base.M, base.C, base.K, terms)


S = np.concatenate(
    [0.3 + 1j * np.geomspace(0.1, 5e3, 40), 2.0 - 1j * np.array([1.0, 40.0]), [0.05 + 0j]]
)


@pytest.mark.parametrize("damping", [C, C + GYRO], ids=["symmetric", "gyroscopic"])
def test_transfer_and_compliance_against_inverses_by_hand(damping):
    system = system_of(damping)
    base = surrogate(system, DT)
    model = _Model(system, base)
    assert model.symmetric == (damping is C)
    G, compliance = model.transfer_and_compliance(S)
    inverse = np.linalg.inv(system_by_hand(S, damping))
    inverse_s = np.linalg.inv(surrogate_by_hand(S, base))
    size = np.abs(inverse).max()
    np.testing.assert_allclose(np.moveaxis(compliance, -1, 0), inverse_s, rtol=0, atol=1e-12 * size)
    for transfer in (G, model.transfer(S)):
        np.testing.assert_allclose(
            np.moveaxis(transfer, -1, 0), inverse - inverse_s, rtol=0, atol=1e-12 * size
        )


def test_the_load_of_band_zero_against_the_formula():
    """B(s) = (P_A - D(0) u0) / s + P_B / s^2 + M v0 + the knots between samples'
    sum_k (J_k / s + T_k / s^2) e^{-s tau_k}, for a batch of two, with P_A varying over the
    bins and P_B the same at every bin."""
    rng = np.random.default_rng(4)
    system = system_of(C)
    model = _Model(system, surrogate(system, DT))
    n, batch, bins = 3, 2, S.size
    p_a = rng.standard_normal((batch, n, bins)) + 1j * rng.standard_normal((batch, n, bins))
    p_b = rng.standard_normal((batch, n))
    u0, v0 = rng.standard_normal((batch, n)), rng.standard_normal((batch, n))
    off = (np.array([0.013, 0.4]), rng.standard_normal((n, 2)), rng.standard_normal((n, 2)))
    parts = model.load_parts((p_a, p_b), u0, v0)
    ours = model.load(S, parts, slice(None), off)  # (n, batch, bins)
    static = K + 0.0 * K1 + 0.0 * K2  # D(0): neither term has a static share
    times, jumps, turns = off
    for b in range(batch):
        expected = (p_a[b] - (static @ u0[b])[:, None]) / S + p_b[b][:, None] / S**2
        expected += (M @ v0[b])[:, None]
        for k, tau in enumerate(times):
            expected += (jumps[:, k, None] / S + turns[:, k, None] / S**2) * np.exp(-S * tau)
        np.testing.assert_allclose(ours[:, b], expected, rtol=1e-13, atol=1e-13)
