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
