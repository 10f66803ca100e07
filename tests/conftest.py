import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

import specdyn as sd

PATTERN = np.array([[3.0, -2.0, 0.0], [-2.0, 3.0, -1.0], [0.0, -1.0, 3.0]])


@pytest.fixture
def paper_matrices():
    """Eq. (63) of the paper: M, C, K."""
    return np.diag([10.0, 10.0, 5.0]), 40.0 * PATTERN, 1000.0 * PATTERN


@pytest.fixture
def paper_system(paper_matrices):
    return sd.System(*paper_matrices)
