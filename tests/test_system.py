"""The System as a value: assignment raises, a change gives a new System with its own modes."""

import pickle

import numpy as np
import pytest
import scipy.linalg

import specdyn as sd
from systems import SHEAR_MASSES as MASSES
from systems import SHEAR_STOREYS as STOREYS
from systems import shear_stiffness_by_hand as stiffness_by_hand

K = 100.0 * np.array([[2.0, -1.0], [-1.0, 1.0]])
M = np.diag([1.0, 2.0])


def exact_frequencies(mass, stiffness):
    return np.sqrt(scipy.linalg.eigh(stiffness, mass, eigvals_only=True))


@pytest.mark.parametrize("name", ["M", "C", "K", "memory", "modes", "token", "anything"])
def test_assignment_raises(name):
    system = sd.System(M, 0.1 * M, K)
    with pytest.raises(AttributeError, match=f"immutable: `{name}` cannot be assigned"):
        setattr(system, name, 2 * K)


def test_deletion_raises():
    system = sd.System(M, 0.1 * M, K)
    with pytest.raises(AttributeError, match="immutable"):
        del system.K


def test_the_matrices_are_read_only():
    system = sd.System(M, 0.1 * M, K)
    with pytest.raises(ValueError, match="read-only"):
        system.K[0, 0] = 1.0


def test_no_stale_modes_after_a_change():
    """The issue's example: modes computed, then K changed, then a solve."""
    system = sd.System(M, 0.1 * M, K)
    assert system.modes.omega.size == 2  # computed and kept
    with pytest.raises(AttributeError):
        system.K = 2 * K
    stiffer = system.replace(K=2 * K)
    np.testing.assert_allclose(stiffer.natural_frequencies, exact_frequencies(M, 2 * K), rtol=1e-13)
    np.testing.assert_allclose(system.natural_frequencies, exact_frequencies(M, K), rtol=1e-13)
    # and a solve on the new model uses the new frequencies: free vibration in its first mode
    shape = scipy.linalg.eigh(2 * K, M)[1][:, 0]
    t = np.arange(512) * 0.01
    res = sd.solve(stiffer.replace(C=np.zeros((2, 2))), t, np.zeros((2, t.size)), u0=shape)
    omega = exact_frequencies(M, 2 * K)[0]
    np.testing.assert_allclose(res.u, shape[:, None] * np.cos(omega * t), atol=1e-10)


def test_replace_keeps_what_is_not_changed():
    system = sd.System.rayleigh(M, K, 0.1, 0.01)
    assert system.replace(memory=[sd.Maxwell(0.1 * K, 0.01)]).rayleigh_coefficients == (0.1, 0.01)
    changed = system.replace(K=2 * K)
    assert changed.rayleigh_coefficients is None  # C is no longer alpha M + beta K of it
    np.testing.assert_array_equal(changed.C, system.C)
    np.testing.assert_array_equal(changed.M, system.M)


def test_replace_refuses_unknown_parts():
    with pytest.raises(TypeError, match="unexpected keyword.*stiffness"):
        sd.System(M, 0.1 * M, K).replace(stiffness=K)


def test_replace_keeps_a_truncation():
    system = sd.System(M, 0.1 * M, K, n_modes=1)
    assert system.replace(K=2 * K).modes.omega.size == 1


def test_a_pickled_system_is_frozen_too():
    system = pickle.loads(pickle.dumps(sd.System.rayleigh(M, K, 0.1, 0.01)))
    assert system.rayleigh_coefficients == (0.1, 0.01)
    with pytest.raises(AttributeError, match="immutable"):
        system.K = K


def test_system_from_a_view_does_not_alias_its_base():
    base = np.array([[30.0, -10, 0], [-10, 10, 0], [0, 0, 1]])
    system = sd.System(np.eye(2), np.zeros((2, 2)), base[:2, :2])
    frequencies = system.natural_frequencies.copy()
    base[0, 0] = 1e6
    np.testing.assert_array_equal(system.K, [[30.0, -10], [-10, 10]])
    np.testing.assert_array_equal(system.natural_frequencies, frequencies)


def test_a_pickled_system_carries_no_caches_and_solves_alike():
    system = sd.System(1.0, 0.1, 4.0)
    t = np.arange(2**14) * 0.01
    f = np.sin(t)
    first = sd.solve(system, t, f, [1.0])
    assert len(pickle.dumps(system)) < 2000
    again = pickle.loads(pickle.dumps(system))
    np.testing.assert_array_equal(sd.solve(again, t, f, [1.0]).u, first.u)


def test_participation_factors_and_effective_masses():
    system = sd.System.shear_building(MASSES, STOREYS)
    factors, effective = system.participation()
    # independent: the generalised eigenproblem by scipy, modes normalised to phi^T M phi = 1
    _, phi = scipy.linalg.eigh(stiffness_by_hand(), np.diag(MASSES))
    expected = phi.T @ MASSES
    np.testing.assert_allclose(np.abs(factors), np.abs(expected), rtol=1e-10)
    assert effective.sum() == pytest.approx(MASSES.sum(), rel=1e-12)
    assert "eff. mass" in system.summary() and "%" in system.summary()
