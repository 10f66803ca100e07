"""The first-order form of ``M u'' + C u' + K u (+ rational memory terms) = f``.

State matrices ``x' = A x + B f`` with ``x = [u; v]`` (and the internal variables of the
Maxwell branches), the state eigenvalues (the characteristic values), the initial state,
and the acceleration kernels ``a = M^-1 (f - C v - K u)``: functions of the matrices,
which `System` calls and keeps once per instance.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from specdyn._blas import gemm_into, matmul_new
from specdyn.memory import Branches
from specdyn.modal_analysis import Modes, characteristic_values


def state_matrices(
    M: NDArray[np.float64], C: NDArray[np.float64], K: NDArray[np.float64], branches: Branches
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(A, B)`` of ``x' = A x + B f``, ``x = [u; v; y_1; ...]`` (read-only).

    Each Maxwell branch ``S_b = V_b diag(k_b) V_b^T`` of `branches` adds internal variables
    ``tau_b y_b' = V_b^T u - y_b`` and the force ``V_b diag(k_b) (V_b^T u - y_b)``.
    """
    n = M.shape[0]
    stiff, couple, internal, rates = branches.assembled(K)
    r = rates.size
    factor = scipy.linalg.cho_factor(M)
    A = np.zeros((2 * n + r, 2 * n + r))
    A[:n, n : 2 * n] = np.eye(n)
    A[n : 2 * n, :n] = -scipy.linalg.cho_solve(factor, stiff)
    A[n : 2 * n, n : 2 * n] = -scipy.linalg.cho_solve(factor, C)
    A[n : 2 * n, 2 * n :] = scipy.linalg.cho_solve(factor, couple)
    A[2 * n :, :n] = rates[:, None] * internal
    A[2 * n :, 2 * n :] = -np.diag(rates)
    B = np.zeros((2 * n + r, n))
    B[n : 2 * n] = scipy.linalg.cho_solve(factor, np.eye(n))
    A.setflags(write=False)
    B.setflags(write=False)
    return A, B


def state_eigenvalues(modes: Modes, rigid_free: bool) -> NDArray[np.complex128]:
    """The 2 n eigenvalues of the first-order form of the modes (read-only).

    Sorted by modulus, then imaginary part. Classical damping: from each mode's (omega, c)
    in closed form; otherwise from the first-order form of the elastic modes (rigid modes
    free of damping, `rigid_free`, are exact zeros).
    """
    if modes.classical:
        values = np.concatenate(characteristic_values(modes.omega, np.diag(modes.modal_damping)))
    else:
        keep = ~modes.rigid if rigid_free else np.ones_like(modes.rigid)
        e = int(np.count_nonzero(keep))
        modal_c = modes.modal_damping[np.ix_(keep, keep)]
        A = np.block([[np.zeros((e, e)), np.eye(e)], [-np.diag(modes.omega[keep] ** 2), -modal_c]])
        n_zero = 2 * (modes.omega.size - e)
        values = np.concatenate([scipy.linalg.eigvals(A), np.zeros(n_zero)])
    scale = max(np.abs(values).max(), np.finfo(float).tiny)
    values = np.where(np.abs(values) <= 1e-12 * scale, 0.0, values)
    values = np.where(np.abs(values.imag) <= 1e-12 * scale, values.real + 0j, values)
    values = values[np.lexsort((values.imag, np.round(np.abs(values), 12)))]
    values.setflags(write=False)
    return values


def initial_state(
    branches: Branches, u0: NDArray[np.float64], v0: NDArray[np.float64]
) -> NDArray[np.float64]:
    """``[u0, v0, y0]`` relaxed at u0 (each internal variable of a branch at ``V_b^T u0``)."""
    internal = [vectors.T @ u0 for vectors in branches.vectors]
    return np.concatenate([u0, v0, *internal])


def mass_inverse_products(
    M: NDArray[np.float64], C: NDArray[np.float64], K: NDArray[np.float64]
) -> tuple[NDArray[np.float64], ...]:
    """``(M^-1, M^-1 C, M^-1 K)`` by one Cholesky factorisation of M: LAPACK's potrf and
    potrs as `scipy.linalg.cho_factor` and `cho_solve` call them, without their checks
    (a System's matrices are checked; on a few dofs the checks cost more than the solves)."""
    factor, info = scipy.linalg.lapack.dpotrf(M, lower=0, clean=0)
    if info != 0:
        factor = scipy.linalg.cho_factor(M)[0]  # (raises scipy's own error)
    return tuple(
        scipy.linalg.lapack.dpotrs(factor, x, lower=0)[0] for x in (np.eye(M.shape[0]), C, K)
    )


def state_products(products: tuple[NDArray[np.float64], ...]):
    """``(M^-1, [M^-1 K, M^-1 C], d)`` from `mass_inverse_products`: d the diagonal of M^-1
    when M^-1 is diagonal (lumped masses: M^-1 f is then a scaling of f's rows), else None."""
    minv, minv_c, minv_k = products
    diagonal = np.diag(minv).copy()
    lumped = diagonal if np.count_nonzero(minv) == np.count_nonzero(diagonal) else None
    if lumped is not None:
        lumped.setflags(write=False)
    return minv, np.hstack([minv_k, minv_c]), lumped


def acceleration(
    products: tuple[NDArray[np.float64], ...],
    f: NDArray[np.float64],
    u: NDArray[np.float64],
    v: NDArray[np.float64],
) -> NDArray[np.float64]:
    """``a = M^-1 (f - C v - K u)`` with the `mass_inverse_products`."""
    minv, minv_c, minv_k = products
    a = matmul_new(minv, f, float)
    gemm_into(a, minv_c, v, alpha=-1.0)
    gemm_into(a, minv_k, u, alpha=-1.0)
    return a


def acceleration_from_state(
    products, f: NDArray[np.float64], state: NDArray[np.float64]
) -> NDArray[np.float64]:
    """``a = M^-1 f - [M^-1 K, M^-1 C] [u; v]`` with the `state_products`: two products,
    or a scaling and a product for lumped masses (the same numbers: the product's other
    terms are exact zeros)."""
    minv, stiffness_and_damping, lumped = products
    a = matmul_new(minv, f, float) if lumped is None else np.multiply(f, lumped[:, None])
    gemm_into(a, stiffness_and_damping, state, alpha=-1.0)
    return a


def from_states(
    states: NDArray[np.float64],
    f: NDArray[np.float64],
    *,
    products: tuple[NDArray[np.float64], ...] | None = None,
    matrices: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None,
):
    """u, v and a = v' (each (n, n_t)) from first-order states and the force.

    Give the state `matrices` (A, B) of a system with memory terms, the
    `mass_inverse_products` of one without.
    """
    if matrices is None:
        if products is None:
            raise TypeError("from_states() needs `products` or `matrices`")
        n = products[0].shape[0]
        u, v = states[:n], states[n : 2 * n]
        return u, v, acceleration(products, f, u, v)
    A, B = matrices
    n = B.shape[1]
    u, v = states[:n], states[n : 2 * n]
    return u, v, A[n : 2 * n] @ states + B[n : 2 * n] @ f
