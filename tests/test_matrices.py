"""The matrices of a model (`specdyn.matrices`): lumped masses, the checks of sparse M, K."""

import numpy as np
import pytest

import specdyn as sd
from systems import SHEAR_MASSES as MASSES
from systems import shear_stiffness_by_hand as stiffness_by_hand


def test_a_lumped_mass_vector_is_the_diagonal_mass_matrix():
    lumped = sd.System(MASSES, np.zeros((3, 3)), stiffness_by_hand())
    np.testing.assert_array_equal(lumped.M, np.diag(MASSES))


def test_truncated_system_refuses_an_indefinite_stiffness():
    import scipy.sparse

    K = scipy.sparse.diags([1.0, -1.0, 4.0])
    with pytest.raises(ValueError, match="`K` is not positive semi-definite"):
        sd.System(scipy.sparse.eye(3), scipy.sparse.csr_matrix((3, 3)), K, n_modes=2)
