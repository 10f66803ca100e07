"""Modal analysis (`specdyn.modal_analysis`): repeated frequencies, mode shapes kept with
their own frequencies in stiff models, rigid-body modes told from soft elastic ones.

References: closed-form single-dof responses (`reference.sdof_free`, cos t).
"""

import numpy as np
import pytest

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


def test_modes_by_the_direct_driver_equal_scipy_eigh():
    """The generalised problem solved by LAPACK's dsygvd directly is `scipy.linalg.eigh`'s
    own call: the same numbers, bit for bit; a matrix eigh refuses is refused as by eigh."""
    import scipy.linalg

    from specdyn.modal_analysis import _generalised_eigh

    rng = np.random.default_rng(4)
    for n in (1, 3, 40):
        X, Y = rng.standard_normal((2, n, n))
        K, M = X @ X.T, Y @ Y.T + n * np.eye(n)
        for mine, theirs in zip(_generalised_eigh(K, M), scipy.linalg.eigh(K, M)):
            assert np.array_equal(mine, theirs)
    K[0, 0] = np.nan
    with pytest.raises(ValueError, match="infs or NaNs"):
        _generalised_eigh(K, M)


@pytest.mark.parametrize("n", [3, 90, 200])
def test_modal_damping_by_row_blocks_is_the_product(n):
    """Phi^T C Phi by blocks of rows (BLAS on the calling thread) against numpy's product
    (the same sums; to round-off where numpy's product is threaded)."""
    from specdyn.modal_analysis import _product

    rng = np.random.default_rng(n)
    A, B = rng.standard_normal((2, n, n))
    np.testing.assert_allclose(_product(A.T, B), A.T @ B, rtol=0, atol=1e-13 * n)
    np.testing.assert_allclose(_product(A, B[:, :7]), A @ B[:, :7], rtol=0, atol=1e-13 * n)


def test_no_repeated_frequency_leaves_the_shapes_as_eigh_gave_them():
    """Without a repeated frequency nothing is rotated: the shapes are eigh's (a zero in them
    +0), and a repeated one is still rotated to diagonalise the damping."""
    import scipy.linalg

    M, K = np.eye(3), np.diag([1.0, 4.0, 9.0])
    C = np.diag([0.1, 0.2, 0.3])
    modes = sd.System(M, C, K).modes
    _, shapes = scipy.linalg.eigh(K, M)
    assert np.array_equal(modes.shapes, shapes)
    assert not np.signbit(modes.shapes[modes.shapes == 0]).any()
    assert modes.shapes.flags.c_contiguous
    C = np.array([[0.3, 0.1, 0.0], [0.1, 0.3, 0.0], [0.0, 0.0, 0.2]])
    modes = sd.System(M, C, np.diag([4.0, 4.0, 9.0])).modes
    assert modes.classical
    np.testing.assert_allclose(np.diag(modes.modal_damping)[:2], [0.2, 0.4], atol=1e-15)
