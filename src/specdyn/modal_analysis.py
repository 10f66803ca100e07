"""Modal analysis of (K, M) with the damping C: real normal modes, repeated frequencies,
rigid-body modes, classical damping and the characteristic values of a mode.

Functions of the matrices only (they know nothing of `System`, which calls them): all the
modes of dense matrices (`scipy.linalg.eigh`), or the lowest of sparse ones
(`scipy.sparse.linalg.eigsh`, shift-invert just below zero).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg
import scipy.sparse
import scipy.sparse.linalg
from numpy.typing import NDArray

from specdyn._blas import THREAD_FREE_REAL, gemm_into
from specdyn.matrices import stiffness_shift

#: Damping is classical when the modal damping Phi^T C Phi, in a basis of real modes chosen
#: within each group of repeated frequencies, is diagonal: its off-diagonal part (symmetric
#: and skew alike) at most CLASSICAL_RTOL of its norm.
CLASSICAL_RTOL = 1e-8
#: A mode is rigid when its Omega^2 is zero to round-off: at most RIGID_EPS_FACTOR * n * eps
#: times the largest |Omega^2| (the absolute accuracy of a symmetric eigensolver).
RIGID_EPS_FACTOR = 16.0
#: Natural frequencies squared within this relative distance are one repeated frequency.
REPEATED_RTOL = 1e-10


@dataclass(frozen=True)
class Modes:
    """Real normal modes of (K, M), mass-normalised (the paper's eq. 39).

    Attributes
    ----------
    omega : ndarray (n_modes,)
        Natural frequencies in rad/s, ascending; exactly 0 for rigid-body modes.
    shapes : ndarray (n_dof, n_modes)
        Mode shapes Phi with Phi.T M Phi = I and Phi.T K Phi = diag(omega**2).
    modal_damping : ndarray (n_modes, n_modes)
        Phi.T C Phi; diagonal (to round-off) when the damping is classical.
    zeta : ndarray (n_modes,)
        Damping ratios c_kk / (2 omega_k); NaN for rigid-body modes.
    classical : bool
        Whether ``Phi.T C Phi`` is diagonal (within `CLASSICAL_RTOL`) in these modes.

    Examples
    --------
    A `System` finds its modes when asked (``system.modes``):

    >>> import numpy as np, specdyn as sd
    >>> modes = sd.System(np.eye(2), np.zeros((2, 2)), [[200.0, -100.0], [-100.0, 100.0]]).modes
    >>> modes.omega.round(4)
    array([ 6.1803, 16.1803])
    >>> np.allclose(modes.shapes.T @ modes.shapes, np.eye(2))  # M = I: orthonormal
    True
    """

    omega: NDArray[np.float64]
    shapes: NDArray[np.float64]
    modal_damping: NDArray[np.float64]
    zeta: NDArray[np.float64]
    classical: bool

    @property
    def rigid(self) -> NDArray[np.bool_]:
        """Which modes are rigid-body modes (``omega == 0``), (n_modes,) booleans.

        Examples
        --------
        >>> import numpy as np, specdyn as sd
        >>> K = np.array([[100.0, -100.0], [-100.0, 100.0]])  # two masses, one spring
        >>> sd.System(np.eye(2), np.zeros((2, 2)), K).modes.rigid
        array([ True, False])
        """
        return self.omega == 0.0


def normal_modes(M, C, K, request: tuple | None = None) -> Modes:
    """The real normal modes of (K, M) and the modal damping of C (see `Modes`).

    Dense M, C, K: all the modes. Sparse ones with `request` = ``(n_modes, cutoff)`` (from
    `mode_request`): the lowest ones only (`scipy.sparse.linalg.eigsh`, shift-invert).
    """
    if request is not None:
        omega2, shapes = lowest_modes(M, K, *request)
        modal_c = shapes.T @ (C @ shapes)
    else:
        omega2, shapes = _generalised_eigh(K, M)
        modal_c = _product(_product(shapes.T, C), shapes)
    omega2[np.abs(omega2) <= rigid_threshold(omega2, M.shape[0])] = 0.0
    shapes, modal_c = _diagonalise_in_repeated_groups(omega2, shapes, modal_c)
    classical = _is_diagonal(modal_c)
    omega = np.sqrt(omega2)
    diag = np.diag(modal_c).copy()
    with np.errstate(divide="ignore", invalid="ignore"):
        zeta = np.where(omega > 0, diag / (2 * np.where(omega > 0, omega, 1.0)), np.nan)
    for array in (omega, shapes, modal_c, zeta):
        array.setflags(write=False)
    return Modes(omega, shapes, modal_c, zeta, classical)


def _generalised_eigh(K, M):
    """``scipy.linalg.eigh(K, M)``: the same LAPACK driver (dsygvd) with the same arguments,
    called directly for finite float matrices (eigh's checks cost several times the solve
    on a few dofs); anything else, or a failure, goes to eigh itself (and its errors)."""
    if (
        K.dtype == M.dtype == np.float64
        and K.ndim == M.ndim == 2
        and np.isfinite(K).all()
        and np.isfinite(M).all()
    ):
        values, vectors, info = scipy.linalg.lapack.dsygvd(K, M, itype=1, jobz="V", uplo="L")
        if info == 0:
            return values, vectors
    return scipy.linalg.eigh(K, M)


def rigid_modes_free_of_damping(modes: Modes, C) -> bool:
    """Whether C Phi_r = 0 = C^T Phi_r for the rigid-body modes Phi_r (dampers between masses).

    Then the rigid-body modes decouple from the elastic ones whatever the damping.
    """
    phi_r = modes.shapes[:, modes.rigid]
    if phi_r.shape[1] == 0:
        return False
    norm_c = scipy.sparse.linalg.norm(C) if scipy.sparse.issparse(C) else np.linalg.norm(C)
    bound = 1e-10 * max(norm_c, np.finfo(float).tiny) * np.linalg.norm(phi_r)
    return bool(np.linalg.norm(C @ phi_r) <= bound and np.linalg.norm(C.T @ phi_r) <= bound)


def characteristic_values(omega, c):
    """lam1, lam2 = -c/2 +- sqrt(c^2/4 - omega^2), the roots of s^2 + c s + omega^2 (eq. 42).

    lam1 has Im >= 0 (and is the larger real value for an over-damped mode).
    """
    omega, c = np.asarray(omega, dtype=float), np.asarray(c, dtype=float)
    mean = -0.5 * c
    delta = np.sqrt((mean**2 - omega**2).astype(complex))
    delta = np.where(delta.imag < 0, -delta, delta)
    return mean + delta, mean - delta


def rigid_threshold(omega2: NDArray[np.float64], n_dof: int) -> float:
    """|Omega^2| at or below which a mode is rigid: zero to the eigensolver's round-off."""
    scale = max(np.abs(omega2).max(initial=0.0), np.finfo(float).tiny)
    return RIGID_EPS_FACTOR * n_dof * np.finfo(float).eps * scale


def _is_diagonal(modal_c: NDArray[np.float64]) -> bool:
    """Whether Phi^T C Phi is diagonal to `CLASSICAL_RTOL` (its skew part counts as coupling)."""
    off = modal_c - np.diag(np.diag(modal_c))
    size = max(np.linalg.norm(modal_c), np.finfo(float).tiny)
    return bool(np.linalg.norm(off) <= CLASSICAL_RTOL * size)


def _diagonalise_in_repeated_groups(omega2, shapes, modal_c):
    """Rotate the modes of a repeated frequency so that they diagonalise Phi.T C Phi if any
    basis of that eigenspace does.

    `eigh` picks any basis of a repeated eigenvalue's eigenspace; a rotation within it keeps
    Phi.T K Phi diagonal. Only frequencies equal to `REPEATED_RTOL` of their own size form a
    group (never modes of different frequencies in a stiff model), and each group is
    rotated by the eigenvectors of its block of the symmetric part of the modal damping;
    whether the result is diagonal (skew, gyroscopic parts are not) is `_is_diagonal`'s
    question.
    """
    floor = rigid_threshold(omega2, omega2.size)
    # a group starts with two neighbours within the tolerance; with none there is nothing
    # to rotate (the products with the identity, in one pass: the same numbers, -0 as +0)
    values = omega2.tolist()
    if not any(
        b - a <= max(REPEATED_RTOL * abs(b), floor if a == 0 else 0.0)
        for a, b in zip(values, values[1:])
    ):
        return np.add(shapes, 0.0, order="C"), np.add(modal_c, 0.0, order="C")
    rotation = np.eye(omega2.size)
    start = 0
    while start < omega2.size:
        stop = start + 1
        while stop < omega2.size and omega2[stop] - omega2[start] <= max(
            REPEATED_RTOL * abs(omega2[stop]), floor if omega2[start] == 0 else 0.0
        ):
            stop += 1
        if stop - start > 1:
            block = modal_c[start:stop, start:stop]
            _, rotation[start:stop, start:stop] = np.linalg.eigh((block + block.T) / 2)
            omega2[start:stop] = omega2[start:stop].mean()
        start = stop
    return _product(shapes, rotation), _product(_product(rotation.T, modal_c), rotation)


def _product(a, b):
    """``a @ b`` (dense, real), on the calling thread for a small model: by blocks of whole
    rows that BLAS does without its threads, which spin on a busy machine (the modal damping
    of 100 dofs took 2 to 3 ms with two threads, 0.1 ms on one). The blocks hold a multiple
    of 16 rows, so that each entry is summed as in one single-threaded product (the same
    groups of rows in the kernels: measured bit for bit). A larger product is numpy's."""
    rows, inner = a.shape
    columns = b.shape[1]
    step = THREAD_FREE_REAL // max(1, inner * columns) // 16 * 16
    if step == 0 or rows <= step:
        return a @ b
    out = np.empty((rows, columns))
    a, b = np.ascontiguousarray(a, dtype=float), np.ascontiguousarray(b, dtype=float)
    for start in range(0, rows, step):
        gemm_into(out[start : start + step], a[start : start + step], b, beta=0.0)
    return out


def mode_request(modes, cutoff, n_dof):
    """``(n_modes, cutoff)`` checked: the lowest `modes` modes or those up to `cutoff` rad/s
    (one of the two) of a model of `n_dof` dofs."""
    if modes is not None and cutoff is not None:
        raise ValueError("give `n_modes` or `cutoff`, not both")
    if modes is not None:
        whole = isinstance(modes, (int, np.integer)) and not isinstance(modes, bool)
        if not whole or not 1 <= modes <= n_dof:
            raise ValueError(f"`n_modes` must be a whole number from 1 to {n_dof}; got {modes!r}")
    if cutoff is not None and not (
        isinstance(cutoff, (int, float, np.integer, np.floating))
        and not isinstance(cutoff, bool)
        and np.isfinite(cutoff)
        and cutoff > 0
    ):
        raise ValueError(f"`cutoff` must be a positive frequency in rad/s; got {cutoff!r}")
    return modes, cutoff


def lowest_modes(M, K, count, cutoff):
    """The lowest modes of (K, M): `count` of them, or all up to `cutoff` rad/s."""
    n = M.shape[0]
    # shift-invert just below zero, so that a singular K (rigid modes) is fine
    sigma = -stiffness_shift(M, K)

    def solve(k):
        if k >= n - 1:  # eigsh needs k < n: the dense solver for (almost) all modes
            values, vectors = scipy.linalg.eigh(K.toarray(), M.toarray())
            return values[:k], vectors[:, :k]
        values, vectors = scipy.sparse.linalg.eigsh(
            K.tocsc(), k=k, M=M.tocsc(), sigma=sigma, which="LM"
        )
        order = np.argsort(values)
        return values[order], vectors[:, order]

    if count is not None:
        values, vectors = solve(count)
    else:
        k = min(20, n)
        while True:
            values, vectors = solve(k)
            if values[-1] > cutoff**2 or k >= n:
                break
            k = min(2 * k, n)
        keep = values <= cutoff**2
        keep[0] = True
        values, vectors = values[keep], vectors[:, keep]
    if values.min() < -rigid_threshold(values, n):
        raise ValueError(
            f"`K` is not positive semi-definite (eigenvalue {values.min():.3g} of (K, M))"
        )
    # mass-normalise (eigsh does, up to round-off), with a deterministic sign
    norms = np.sqrt(np.einsum("ik,ik->k", vectors, M @ vectors))
    vectors = vectors / norms
    signs = np.sign(vectors[np.argmax(np.abs(vectors), axis=0), np.arange(vectors.shape[1])])
    return values, vectors * signs


def static_correction(K: Any, modes: Modes):
    """The quasi-static response of the modes a truncated model leaves out:
    ``(f, rows) -> ((K^-1 - Phi Omega^-2 Phi^T) f)[rows]`` (at the dofs `rows`, all by
    default; f (..., n_dof, n_t)), or None when K is singular (a rigid-body mode).

    Parameters
    ----------
    K : sparse matrix or ndarray (n, n)
        The stiffness.
    modes : Modes
        The modes kept (mass-normalised shapes and natural frequencies).
    """
    if np.any(modes.rigid):
        return None
    try:
        solve = scipy.sparse.linalg.splu(scipy.sparse.csc_matrix(K)).solve
    except RuntimeError:
        return None
    shapes, inverse_w2 = modes.shapes, 1.0 / modes.omega**2

    def correction(f, rows=None):
        flat = f.reshape(-1, f.shape[-2], f.shape[-1])
        every = rows is None or len(rows) == f.shape[-2]
        if every:
            out = np.stack([solve(np.ascontiguousarray(case)) for case in flat])
            out -= shapes @ (inverse_w2[:, None] * (shapes.T @ flat))
        else:
            # the correction's rows (K symmetric: K^-1[rows] = (K^-1 e_rows)^T), then one
            # product with the force (no product of every mode with it)
            unit = np.zeros((f.shape[-2], len(rows)))
            unit[rows, np.arange(len(rows))] = 1.0
            correction_rows = solve(unit).T - shapes[rows] @ (inverse_w2[:, None] * shapes.T)
            out = np.matmul(correction_rows, flat)
        return out.reshape(f.shape[:-2] + out.shape[-2:])

    return correction
