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
tiles small enough (`THREAD_FREE_SIZE` multiply-adds) that the library does each on the
calling thread by itself (OpenBLAS starts its threads above 65536 only). The tiles are
strided parts of the arrays, passed with their leading dimensions to SciPy's BLAS
(`scipy.linalg.cython_blas`, through ctypes): no copies. A product large enough for the
threads to pay (`THREADED_SIZE`, a batch of records) or bound by arithmetic (many rows and a
long inner dimension) is left whole, threads and all. No thread pool is changed here or
anywhere in specdyn.
"""

from __future__ import annotations

import ctypes
import threading

import numpy as np
import scipy.linalg.blas as blas
from scipy.linalg import cython_blas

#: A block of a tall-and-thin product has at most this many multiply-adds (m k n), which
#: BLAS libraries do on the calling thread (SciPy's OpenBLAS starts its threads for zgemm
#: above 65536, measured; the library's default threshold is four times that).
THREAD_FREE_SIZE = 2**16 - 2**12
#: The same for a real product (dgemm), which the library threads from a larger size
#: (measured: above 2**19 multiply-adds).
THREAD_FREE_REAL = 2**19 - 2**15
#: The same for a product with one row (a matrix-vector product for BLAS, which threads it
#: from a smaller size).
THREAD_FREE_VECTOR = 2**11
#: A product of more multiply-adds than this is done whole, with the library's threads:
#: there is enough work for each thread to pay for starting it (a batch of records).
THREADED_SIZE = 2**22
#: Blocks narrower than this would cost more in calls than the threads gain: such a product
#: (many rows and a long inner dimension) is done whole.
MIN_BLOCK = 64
#: Tiles are at least this wide where they can be (BLAS is faster on wide tiles than on
#: tall ones: measured 180 against 260 us for a 160 x 5 x 1602 product).
WIDE = 256
#: A real product with no accumulation, of at most 3 rows and `EINSUM_WEIGHTS` weights
#: (rows x inner) or of one row and at most `EINSUM_ROW`, is made by numpy's own loops
#: (`numpy.einsum`, never threaded): faster than BLAS on so few rows (measured on 65538
#: columns: 3 x 3 weights 0.19 against 0.22 ms alone, 0.25 against 0.32 in a solve;
#: 1 x 3 0.07 against 0.27, 1 x 64 1.6 against 4.8; 3 x 6 and 4 x 2 even).
EINSUM_WEIGHTS = 9
EINSUM_ROW = 64


def gemm_into(out, weights, x, alpha=1.0, beta=1.0):
    """``out = beta out + alpha weights @ x`` in place; `out` and `x` 2-D and C-contiguous
    (`x` may also be a slice of columns of such an array); `alpha` and `beta` real when
    `weights` are real and `out` complex.

    A tall and thin product goes in blocks of columns (or of rows) that BLAS does on the
    calling thread (see the module); a real one of very few rows, by `numpy.einsum`.
    """
    if np.iscomplexobj(out) and not np.iscomplexobj(weights) and x.dtype == np.complex128:
        # real weights on complex data: one real product on the interleaved (re, im) pairs
        # (a quarter of the complex product's arithmetic)
        if out.flags.c_contiguous and x.flags.c_contiguous:
            gemm_into(out.view(np.float64), weights, x.view(np.float64), alpha, beta)
            return out
    dtype = complex if np.iscomplexobj(out) else float
    if not out.flags.c_contiguous or out.dtype != dtype:  # the tiles need contiguous rows
        target = np.ascontiguousarray(out, dtype=dtype)
        out[...] = gemm_into(target, weights, x, alpha, beta)
        return out
    weights = np.ascontiguousarray(weights, dtype=dtype)
    x = np.ascontiguousarray(x, dtype=dtype)
    rows, inner = weights.shape
    if beta == 0.0 and dtype is float and _einsum_pays(rows, inner):
        return np.einsum("ij,jk->ik", weights if alpha == 1.0 else alpha * weights, x, out=out)
    columns = x.shape[1]
    if rows == 1:
        size = THREAD_FREE_VECTOR
    else:
        size = THREAD_FREE_SIZE if dtype is complex else THREAD_FREE_REAL
    work = rows * inner * columns
    if work <= size or work > THREADED_SIZE:
        return _gemm(out, weights, x, alpha, beta)
    # tiles of at most `size` multiply-adds: whole rows where the rows are few
    height = rows if rows * inner * WIDE <= size else max(1, size // (inner * WIDE))
    width = min(columns, max(1, size // (height * inner)))
    height = min(rows, max(1, size // (inner * width)))
    if width < MIN_BLOCK and height < 2:  # a long inner dimension: bound by arithmetic
        return _gemm(out, weights, x, alpha, beta)
    _tiled(out, weights, x, alpha, beta, height, width)
    return out


def _einsum_pays(rows: int, inner: int) -> bool:
    """Whether a real product of `rows` x `inner` weights goes faster by `numpy.einsum`."""
    if rows == 1:
        return inner <= EINSUM_ROW
    return rows <= 3 and rows * inner <= EINSUM_WEIGHTS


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


#: PYFUNCTYPE: the call keeps the GIL, as SciPy's own BLAS wrappers do, so that products
#: from several Python threads reach OpenBLAS one at a time, as they always have.
_PROTOTYPE = ctypes.PYFUNCTYPE(None, *([ctypes.c_void_p] * 13))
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


class _Arguments(threading.local):
    """The BLAS call's arguments, one set per thread (BLAS reads them through pointers)."""

    def __init__(self) -> None:
        self.ints = [ctypes.c_int() for _ in range(6)]  # m, n, k, lda, ldb, ldc
        self.no = ctypes.c_char(b"N")
        self.scalars = {kind: np.zeros(2, dtype=kind) for kind in (float, complex)}
        self.addresses = [ctypes.addressof(value) for value in self.ints]


_ARGUMENTS = _Arguments()


def _tiled(out, weights, x, alpha, beta, height, width):
    """``out = beta out + alpha weights @ x`` by tiles of `height` rows and `width` columns,
    each by one BLAS call on the strided tile. In the Fortran view out^T = x^T weights^T,
    the tile (rows r, columns c) is ``out^T[c, r] = x^T[c, :] weights^T[:, r]``."""
    gemm = _kernel("zgemm" if np.iscomplexobj(out) else "dgemm")
    item = out.itemsize
    rows, inner = weights.shape
    columns = out.shape[1]
    arguments = _ARGUMENTS
    m, n, k, lda, ldb, ldc = arguments.ints
    m_, n_, k_, lda_, ldb_, ldc_ = arguments.addresses
    k.value, lda.value, ldb.value = inner, x.strides[0] // item, inner
    ldc.value = out.strides[0] // item
    scalars = arguments.scalars[complex if np.iscomplexobj(out) else float]
    scalars[0], scalars[1] = alpha, beta
    alpha_, beta_ = scalars.ctypes.data, scalars.ctypes.data + item
    no_ = ctypes.addressof(arguments.no)
    x_, w_, out_ = x.ctypes.data, weights.ctypes.data, out.ctypes.data
    for top in range(0, rows, height):
        n.value = min(height, rows - top)
        w_top = w_ + top * inner * item
        out_top = out_ + top * ldc.value * item
        for left in range(0, columns, width):
            m.value = min(width, columns - left)
            shift = left * item
            gemm(
                no_,
                no_,
                m_,
                n_,
                k_,
                alpha_,
                x_ + shift,
                lda_,
                w_top,
                ldb_,
                beta_,
                out_top + shift,
                ldc_,
            )
