"""Test systems of every kind: non-proportional, over/critically damped, rigid, undamped."""

import numpy as np

import specdyn as sd

M3 = np.diag([1.0, 2.0, 1.5])
K_CHAIN = np.array([[300.0, -100, 0], [-100, 200, -100], [0, -100, 100]])  # fixed at dof 1
K_FREE = np.array([[100.0, -100, 0], [-100, 200, -100], [0, -100, 100]])  # free-free
C_DAMPER = np.diag([5.0, 0.0, 0.0])  # one discrete damper to ground at dof 1
C_BETWEEN = np.zeros((3, 3))
C_BETWEEN[:2, :2] = 3.0 * np.array([[1.0, -1.0], [-1.0, 1.0]])  # a damper between dofs 1, 2
GYRO = np.array([[0.0, 2.0, 0.0], [-2.0, 0.0, 0.0], [0.0, 0.0, 0.0]])


def sdof(zeta, m=2.0, k=50.0):
    return m, 2 * zeta * np.sqrt(m * k), k


SYSTEMS = {
    "non-proportional chain, one damper": (M3, C_DAMPER, K_CHAIN),
    "sdof over-damped": sdof(3.0),
    "sdof critically damped": sdof(1.0),
    "sdof zeta = 1 - 1e-9": sdof(1 - 1e-9),
    "sdof zeta = 1 + 1e-9": sdof(1 + 1e-9),
    "sdof lightly damped": sdof(0.002),
    "over- and under-damped modes": (
        M3,
        sd.System.modal_damping(M3, K_CHAIN, [0.05, 2.0, 1.0], overdamped=True).C,
        K_CHAIN,
    ),
    "over- and under-damped, non-classical": (M3, np.diag([60.0, 0, 0]) + 0.001 * K_CHAIN, K_CHAIN),
    "free-free chain, damper between masses": (M3, C_BETWEEN, K_FREE),
    "free-free chain, Rayleigh (damped rigid mode)": (M3, 0.3 * M3 + 0.01 * K_FREE, K_FREE),
    "free-free chain, damper to ground too": (M3, C_BETWEEN + np.diag([0, 0, 0.7]), K_FREE),
    "rigid sdof": (2.0, 0.0, 0.0),
    "undamped chain": (M3, np.zeros((3, 3)), K_CHAIN),
    "gyroscopic and damped": (M3, GYRO + C_DAMPER, K_CHAIN),
}


def case(name, n_samples=97, seed=0):
    M, C, K = SYSTEMS[name]
    n = np.atleast_2d(M).shape[0]
    rng = np.random.default_rng(seed)
    t = 0.1 + np.arange(n_samples) * 0.05
    f = rng.standard_normal((n, n_samples)) + 0.4  # non-zero mean force
    u0 = 0.01 * np.arange(1, n + 1)
    v0 = 0.1 * np.ones(n)
    return M, C, K, t, f, u0, v0


# a three-storey shear building: floor masses and storey stiffnesses, bottom up
SHEAR_MASSES = np.array([1.2e5, 1.0e5, 0.8e5])
SHEAR_STOREYS = np.array([2.0e8, 1.5e8, 1.0e8])


def shear_stiffness_by_hand():
    """The stiffness of the shear building SHEAR_MASSES, SHEAR_STOREYS, written out."""
    k1, k2, k3 = SHEAR_STOREYS
    return np.array([[k1 + k2, -k2, 0], [-k2, k2 + k3, -k3], [0, -k3, k3]])
