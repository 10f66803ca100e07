"""Matrix products straight into an output array (BLAS gemm with beta), for the hot paths.

``numpy.matmul`` on a tall-and-thin product allocates its result and an add allocates
again; gemm accumulates in place, which is several times faster on the response arrays.
No thread-pool limits are set here or anywhere in specdyn: the caller's pools stay as they
are (an earlier one-thread limit for small products was measured to gain nothing).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg.blas as blas


def gemm_into(out, weights, x, alpha=1.0, beta=1.0):
    """``out = beta out + alpha weights @ x`` in place; all 2-D and C-contiguous; `alpha`
    and `beta` real when `weights` are real and `out` complex.

    A C-contiguous array is the transpose of a Fortran one, so this is
    ``out^T = beta out^T + alpha x^T weights^T`` for BLAS, without copies.
    """
    complex_ = np.iscomplexobj(out)
    if complex_ and not np.iscomplexobj(weights) and x.dtype == np.complex128:
        # real weights on complex data: one real product on the interleaved (re, im) pairs
        # (a quarter of the complex product's arithmetic)
        if out.flags.c_contiguous and x.flags.c_contiguous:
            gemm_into(out.view(np.float64), weights, x.view(np.float64), alpha, beta)
            return out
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
