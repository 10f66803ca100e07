import os
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg  # noqa: F401  (loads scipy's OpenBLAS, limited below with numpy's)
from hypothesis import HealthCheck, settings
from threadpoolctl import ThreadpoolController

sys.path.insert(0, str(Path(__file__).parent))

import specdyn as sd

# test_docs_html.py checks a built site: collected only when there is one to check
# (SPECDYN_DOCS_HTML=folder), or when asked to build one (SPECDYN_BUILD_DOCS=1, sphinx
# installed); otherwise it is not collected at all (nothing skipped).
_DOCS_SITE = bool(os.environ.get("SPECDYN_DOCS_HTML")) or (
    os.environ.get("SPECDYN_BUILD_DOCS") == "1"
    and __import__("importlib.util").util.find_spec("sphinx") is not None
)
collect_ignore = [] if _DOCS_SITE else ["test_docs_html.py"]

# Property-based tests: a fixed, fast profile for CI; `HYPOTHESIS_PROFILE=nightly` for a long
# sweep (see the documentation's development page).
settings.register_profile(
    "ci",
    max_examples=40,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
settings.register_profile(
    "nightly",
    max_examples=3000,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

# One BLAS thread for the tests: their matrices are small, and an idle OpenBLAS thread
# spins, which on a loaded 2-core machine made the suite's CPU time vary by half. The tests
# marked `blas_threads` (what specdyn does to the thread pools) run with the pools as they
# were; processes the tests start (dask workers, the console script) are not limited.
_BLAS = ThreadpoolController()  # after scipy.linalg: numpy's and scipy's OpenBLAS
_ONE_BLAS_THREAD = _BLAS.limit(limits=1, user_api="blas")


@pytest.fixture(autouse=True)
def _blas_threads_as_they_were(request):
    if request.node.get_closest_marker("blas_threads") is None:
        yield
        return
    _ONE_BLAS_THREAD.restore_original_limits()
    try:
        yield
    finally:
        _BLAS.limit(limits=1, user_api="blas")


PATTERN = np.array([[3.0, -2.0, 0.0], [-2.0, 3.0, -1.0], [0.0, -1.0, 3.0]])


@pytest.fixture
def paper_matrices():
    """Eq. (63) of the paper: M, C, K."""
    return np.diag([10.0, 10.0, 5.0]), 40.0 * PATTERN, 1000.0 * PATTERN


@pytest.fixture
def paper_system(paper_matrices):
    return sd.System(*paper_matrices)
