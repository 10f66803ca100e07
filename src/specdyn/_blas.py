"""Matrix products straight into an output array (BLAS gemm with beta), for the hot paths.

``numpy.matmul`` on a tall-and-thin product allocates its result and an add allocates
again; gemm accumulates in place, which is several times faster on the response arrays.

The SAM's products are tall and thin: a few rows and a short inner dimension (modes, dofs)
times thousands of bins or samples. They are bound by memory, not arithmetic, so the BLAS
library's own threads gain little on them, and they can cost a great deal: the library's
worker threads spin after each product and, on a busy or shared machine, the calling thread
waits for them (measured on a 2-core VM: a warm non-classical solve at 2^16 took 23 ms with
OpenBLAS's two threads, 11 ms with one). Setting the library's thread count would change it
for the whole process (the caller's products too), so instead such a product is made of
blocks of columns small enough (`THREAD_FREE_SIZE` multiply-adds) that the library does each
on the calling thread by itself (OpenBLAS from 65536 up only). The blocks are strided parts
of the arrays, passed with their leading dimensions to SciPy's BLAS (`scipy.linalg.cython_blas`,
through ctypes): no copies. Products with many rows and a long inner dimension (bound by
arithmetic) are left whole, threads and all. No thread pool is changed here or anywhere in
specdyn.
"""

from __future__ import annotations

import ctypes

import numpy as np
import scipy.linalg.blas as blas
from scipy.linalg import cython_blas

#: A block of a tall-and-thin product has at most this many multiply-adds (m k n), which
#: BLAS libraries do on the calling thread.
THREAD_FREE_SIZE = 2**15
#: The same for a product with one row (a matrix-vector product for BLAS, which threads it
#: from a smaller size).
THREAD_FREE_VECTOR = 2**11
#: Blocks narrower than this would cost more in calls than the threads gain: such a product
#: (many rows and a long inner dimension) is done whole.
MIN_BLOCK = 64


def gemm_into(out, weights, x, alpha=1.0, beta=1.0):
    """``out = beta out + alpha weights @ x`` in place; `out` and `x` 2-D and C-contiguous
    (`x` may also be a slice of columns of such an array); `alpha` and `beta` real when
    `weights` are real and `out` complex.

    A tall and thin product goes in blocks of columns (or of rows) that BLAS does on the
    calling thread (see the module).
    """
    if np.iscomplexobj(out) and not np.iscomplexobj(weights) and x.dtype == np.complex128:
        # real weights on complex data: one real product on the interleaved (re, im) pairs
        # (a quarter of the complex product's arithmetic)
        if out.flags.c_contiguous and x.flags.c_contiguous:
            gemm_into(out.view(np.float64), weights, x.view(np.float64), alpha, beta)
            return out
    dtype = complex if np.iscomplexobj(out) else float
    weights = np.ascontiguousarray(weights, dtype=dtype)
    x = np.ascontiguousarray(x, dtype=dtype)
    rows, inner = weights.shape
    columns = x.shape[1]
    size = THREAD_FREE_VECTOR if rows == 1 else THREAD_FREE_SIZE
    if rows * inner * columns <= size:
        return _gemm(out, weights, x, alpha, beta)
    width = size // (rows * inner)
    if width >= MIN_BLOCK:  # few rows, short inner dimension: blocks of columns
        _blocked_columns(out, weights, x, alpha, beta, width)
        return out
    height = THREAD_FREE_SIZE // (inner * columns)
    if height >= 2:  # many rows, a short product per row: blocks of rows
        for start in range(0, rows, height):
            block = slice(start, start + height)
            _gemm(out[block], weights[block], x, alpha, beta)
        return out
    return _gemm(out, weights, x, alpha, beta)  # bound by arithmetic: BLAS as it likes


def matmul_new(weights, x, dtype):
    """``weights @ x`` into a new C-contiguous array of `dtype` (2-D operands)."""
    out = np.empty((weights.shape[0], x.shape[1]), dtype=dtype)
    return gemm_into(out, weights, x, beta=0.0)


def _gemm(out, weights, x, alpha, beta):
    """One BLAS call: C-contiguous arrays are the transposes of Fortran ones, so this is
    ``out^T = beta out^T + alpha x^T weights^T`` for BLAS, without copies."""
    gemm = blas.zgemm if np.iscomplexobj(out) else blas.dgemm
    result = gemm(alpha, x.T, weights.T, beta=beta, c=out.T, overwrite_c=1)
    if not np.shares_memory(result, out):  # BLAS had to copy: write the result back
        out[...] = result.T
    return out


_PROTOTYPE = ctypes.CFUNCTYPE(None, *([ctypes.c_void_p] * 13))
_KERNELS: dict[str, object] = {}


def _kernel(name):
    """SciPy's BLAS routine `name` (e.g. "zgemm") as a ctypes function (Fortran arguments:
    pointers throughout)."""
    if name not in _KERNELS:  # a race only loads the same pointer twice
        api = ctypes.pythonapi
        api.PyCapsule_GetName.restype = ctypes.c_char_p
        api.PyCapsule_GetName.argtypes = [ctypes.py_object]
        api.PyCapsule_GetPointer.restype = ctypes.c_void_p
        api.PyCapsule_GetPointer.argtypes = [ctypes.py_object, ctypes.c_char_p]
        capsule = cython_blas.__pyx_capi__[name]
        pointer = api.PyCapsule_GetPointer(capsule, api.PyCapsule_GetName(capsule))
        _KERNELS[name] = _PROTOTYPE(pointer)
    return _KERNELS[name]


def _blocked_columns(out, weights, x, alpha, beta, width):
    """``out = beta out + alpha weights @ x`` a block of `width` columns at a time, each by
    one BLAS call on the strided block (Fortran view: out^T[a:b] = x^T[a:b] weights^T)."""
    complex_ = np.iscomplexobj(out)
    gemm = _kernel("zgemm" if complex_ else "dgemm")
    item = out.itemsize
    rows, inner = weights.shape
    columns = out.shape[1]
    # the arguments live in this call's own objects (each thread has its own)
    count = ctypes.c_int()
    dims = [ctypes.c_int(v) for v in (rows, inner, x.strides[0] // item, inner)]
    ldc = ctypes.c_int(out.strides[0] // item)
    scalars = np.array([alpha, beta], dtype=out.dtype)
    no = ctypes.c_char(b"N")
    no_ = ctypes.addressof(no)
    m_, n_, k_, lda_, ldb_ = (ctypes.addressof(v) for v in [count, *dims])
    ldc_ = ctypes.addressof(ldc)
    alpha_, beta_ = scalars.ctypes.data, scalars.ctypes.data + item
    x_, w_, out_ = x.ctypes.data, weights.ctypes.data, out.ctypes.data
    for start in range(0, columns, width):
        count.value = min(width, columns - start)
        offset = start * item
        gemm(no_, no_, m_, n_, k_, alpha_, x_ + offset, lda_, w_, ldb_, beta_, out_ + offset, ldc_)
    # keep the argument objects alive until the last call has returned
    del dims, scalars, no
