"""Modal analysis (`specdyn.modal_analysis`): repeated frequencies, mode shapes kept with
their own frequencies in stiff models, rigid-body modes told from soft elastic ones.

References: closed-form single-dof responses (`reference.sdof_free`, cos t).
"""

import numpy as np

import reference as ref
import specdyn as sd


def test_repeated_frequencies_with_proportional_damping_stay_classical():
    system = sd.System(np.eye(3), 0.3 * np.eye(3), 50 * np.eye(3))
    assert system.is_classically_damped


def test_stiff_model_keeps_each_shape_with_its_frequency():
    M, C, K = np.eye(3), np.diag([0.5, 0.1, 0]), np.diag([1, 1.2, 1e9])
    system = sd.System(M, C, K)
    t = np.arange(501) * 0.01
    exact = ref.sdof_free(1.0, 0.5, 1.0, 1.0, 0.0, t)
    for method in ("sam", "modal"):
        res = sd.solve(system, t, np.zeros((3, 501)), [1, 0, 0], method=method)
        np.testing.assert_allclose(res.u[0], exact, rtol=0, atol=1e-9)
    assert abs(exact[-1] - -0.0366) < 1e-3


def test_soft_elastic_mode_next_to_a_stiff_one_is_not_rigid():
    system = sd.System(np.eye(2), np.zeros((2, 2)), np.diag([1, 1e10]))
    assert system.n_rigid_modes == 0
    t = np.arange(501) * 0.01
    for method in ("sam", "modal"):
        res = sd.solve(system, t, np.zeros((2, 501)), [1, 0], method=method)
        np.testing.assert_allclose(res.u[0], np.cos(t), rtol=0, atol=1e-9)


def test_free_free_chain_still_has_its_rigid_mode():
    K = np.array([[1.0, -1.0], [-1.0, 1.0]]) * 1e6
    assert sd.System(np.eye(2), np.zeros((2, 2)), K).n_rigid_modes == 1


def test_lumped_mass_modes_against_the_closed_form():
    """A diagonal M is scaled away (its own path): masses spread over six decades, a
    coupled pair whose frequencies solve a quadratic, and a repeated frequency whose
    damping (diagonal in the dofs) picks the basis."""
    mass = np.array([1e-3, 1.0, 1.0, 1e3])
    K = np.diag(mass * np.array([4.0, 9.0, 9.0, 16.0]))
    K[0, 3] = K[3, 0] = 0.01
    modes = sd.System(np.diag(mass), np.diag([0.0, 0.2, 0.5, 0.0]), K).modes
    # det(K - w^2 M) of dofs 0 and 3: w^4 - 20 w^2 + (64 - 1e-4) = 0
    big = 10 + np.sqrt(36 + 1e-4)
    expected = np.sqrt([(64 - 1e-4) / big, 9.0, 9.0, big])
    np.testing.assert_allclose(modes.omega, expected, rtol=1e-13)
    phi = modes.shapes
    np.testing.assert_allclose(phi.T @ np.diag(mass) @ phi, np.eye(4), atol=1e-13)
    np.testing.assert_allclose(phi.T @ K @ phi, np.diag(expected**2), atol=1e-12)
    assert modes.classical  # the repeated pair is rotated onto its dampers
    np.testing.assert_allclose(np.diag(modes.modal_damping)[1:3], [0.2, 0.5], atol=1e-14)
