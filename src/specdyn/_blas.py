"""Matrix products straight into an output array (BLAS gemm with beta), for the hot paths.

``numpy.matmul`` on a tall-and-thin product allocates its result and an add allocates
again; gemm accumulates in place, which is several times faster on the response arrays.
"""

from __future__ import annotations

import contextlib

import numpy as np
import scipy.linalg.blas as blas
from threadpoolctl import ThreadpoolController

# After scipy's BLAS is loaded, so that the controller sees every OpenBLAS in the process.
_CONTROLLER = ThreadpoolController()


#: Below this many (case, bin) pairs the SAM's products run on one BLAS thread.
SMALL_PRODUCTS = 2**17


def one_blas_thread(size: int):
    """A context in which BLAS runs on one thread when `size` (cases x bins) is small.

    The SAM's products are tall and thin (a few modes by many bins). For a small record,
    splitting them over threads costs more in waking and joining the threads than it gains,
    and the idle threads spin during the element-wise work between them (measured on 2
    cores: 1.8 times slower at N = 2^16); for large ones the threads pay (about 8 % faster
    at N = 2^20).
    """
    if size > SMALL_PRODUCTS:
        return contextlib.nullcontext()
    try:
        return _CONTROLLER.limit(limits=1, user_api="blas")
    except Exception:  # no BLAS threadpool found: nothing to limit
        return contextlib.nullcontext()


def gemm_into(out, weights, x, alpha=1.0, beta=1.0):
    """``out = beta out + alpha weights @ x`` in place; all 2-D and C-contiguous.

    A C-contiguous array is the transpose of a Fortran one, so this is
    ``out^T = beta out^T + alpha x^T weights^T`` for BLAS, without copies.
    """
    complex_ = np.iscomplexobj(out)
    gemm = blas.zgemm if complex_ else blas.dgemm
    dtype = complex if complex_ else float
    weights = np.ascontiguousarray(weights, dtype=dtype)
    x = np.ascontiguousarray(x, dtype=dtype)
    result = gemm(alpha, x.T, weights.T, beta=beta, c=out.T, overwrite_c=1)
    if not np.shares_memory(result, out):  # BLAS had to copy: write the result back
        out[...] = result.T
    return out


def matmul_new(weights, x, dtype):
    """``weights @ x`` into a new C-contiguous array of `dtype` (2-D operands)."""
    out = np.empty((weights.shape[0], x.shape[1]), dtype=dtype)
    return gemm_into(out, weights, x, beta=0.0)
