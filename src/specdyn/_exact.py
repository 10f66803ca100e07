"""Exact propagation of ``x' = A x + B f(t)`` for a force that is linear on each interval.

Shared by the exact time-domain methods. Over an interval of length h on which the force
goes linearly from ``f_a`` to ``f_b``,

    x(h) = Phi x(0) + Gamma0 f_a + Gamma1 (f_b - f_a),

with ``Phi = exp(A h)``, ``Gamma0 = int_0^h exp(A s) ds B`` and
``Gamma1 = int_0^h exp(A (h - s)) (s / h) ds B``, all read off one matrix exponential of
an augmented matrix (Van Loan, 1978), so that no formula divides by an eigenvalue.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

#: Interval lengths within this relative distance share one set of coefficients.
STEP_GROUP_RTOL = 1e-12


def phi1(z):
    """(e^z - 1) / z, 1 at z = 0, without loss of digits."""
    z = np.asarray(z)
    small = np.abs(z) < 1e-300
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(small, 1.0, np.expm1(z) / np.where(small, 1.0, z))


def phi2(z):
    """(e^z - 1 - z) / z^2, 1/2 at z = 0, without loss of digits (series for small |z|)."""
    z = np.asarray(z)
    small = np.abs(z) < 0.5
    series = np.zeros_like(z, dtype=np.result_type(z, float))
    term = np.full_like(series, 0.5)
    for k in range(3, 22):
        series = series + term
        term = term * z / k
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        direct = (np.expm1(z) - z) / np.where(small, 1.0, z) ** 2
    return np.where(small, series, direct)


def expm_stack(X: NDArray) -> NDArray:
    """exp(X) for a large stack of small matrices (..., k, k), vectorised.

    Scaling and squaring: each matrix is scaled by 2^-s to a 1-norm of at most 1/2, its
    exponential summed as a Taylor series of degree 18 (truncation below 1e-21 there), and
    squared s times. `scipy.linalg.expm` does the same per matrix, in a Python loop.
    """
    X = np.asarray(X)
    norms = np.abs(X).sum(axis=-2).max(axis=-1)
    with np.errstate(divide="ignore"):
        scale = np.maximum(0, np.ceil(np.log2(np.maximum(norms, 1e-300) / 0.5))).astype(int)
    out = np.empty_like(X, dtype=np.result_type(X, float))
    eye = np.eye(X.shape[-1])
    for s in np.unique(scale):
        where = scale == s
        Y = X[where] / 2.0**s
        result = eye + Y / 18.0
        for k in range(17, 0, -1):  # Horner: I + Y/1 (I + Y/2 (... (I + Y/18)))
            result = eye + (Y @ result) / k
        for _ in range(s):
            result = result @ result
        out[where] = result
    return out


def foh_coefficients(A: NDArray, B: NDArray, h: NDArray[np.float64], expm=scipy.linalg.expm):
    """Phi, Gamma0, Gamma1 for each step length in `h` (`expm`: the matrix exponential used;
    `expm_stack` for many steps).

    Parameters
    ----------
    A : array (..., s, s)
    B : array (..., s, p)
    h : array (k,)

    Returns
    -------
    Phi : array (k, ..., s, s); Gamma0, Gamma1 : arrays (k, ..., s, p)
    """
    s, p = B.shape[-2], B.shape[-1]
    batch = A.shape[:-2]
    h = np.asarray(h, dtype=float).reshape((-1,) + (1,) * (len(batch) + 2))
    if s == 1 and p == 1:  # a scalar mode: exp(a h), h phi1(a h) b, h phi2(a h) b
        z = A[np.newaxis] * h
        return np.exp(z), h * phi1(z) * B, h * phi2(z) * B
    size = s + 2 * p
    # Gamma0, Gamma1 are linear in B: B scaled by a power of two to the size of A h (a
    # mass far from 1 would otherwise dominate the norm that sets expm's squarings)
    size_a = float(np.abs(A * h).max(initial=0.0))
    size_b = float(np.abs(B * h).max(initial=0.0))
    balance = 2.0 ** np.round(np.log2(size_a / size_b)) if size_a > 0 and size_b > 0 else 1.0
    augmented = np.zeros((h.shape[0],) + batch + (size, size), dtype=np.result_type(A, B, float))
    augmented[..., :s, :s] = A * h
    augmented[..., :s, s : s + p] = (B * balance) * h
    augmented[..., s : s + p, s + p :] = np.eye(p)
    exponential = expm(augmented)
    return (
        exponential[..., :s, :s],
        exponential[..., :s, s : s + p] / balance,
        exponential[..., :s, s + p :] / balance,
    )


def oscillator_holds(omega, c, h, phi=None):
    """Gamma0, Gamma1 (each (m, 2)) of the modal blocks ``q'' + c q' + omega^2 q = f`` over a
    step h, in closed form: ``A = [[0, 1], [-omega^2, -c]]``, ``B = [0, 1]^T``, c >= 0 (a
    negative c: `foh_coefficients` with `expm_stack`). `phi`: the entries (Phi12, Phi22) of
    ``Phi = exp(A h)`` (`free_response_matrix`) if the caller has them.

    With z1, z2 the eigenvalues of A h, ``phi_k(A h) B = (phi_k[z1, z2] h, ...)``:
    Gamma0 = (h^2 phi1[z1, z2], Phi12) and Gamma1 = (h^2 phi2[z1, z2], h phi1[z1, z2])
    (divided differences). Three forms, each where it keeps its digits:

    - |z| <= 1: the divided differences as their series, in the real symmetric functions
      s = z1 + z2 = -c h and p = z1 z2 = (omega h)^2 (rigid, critical, undamped alike);
    - two real eigenvalues apart (|z1 - z2| >= max(1/2, (|z1| + |z2|) / 5): over-damped):
      ``phi_k[z1, z2] = (phi_k(z1) - phi_k(z2)) / (z1 - z2)`` in real arithmetic (phi_k is
      monotone on the reals: the difference loses at most a factor 10);
    - otherwise (a complex pair, or a real one near critical damping: then the slower
      |z| >= 1/2): the equation of motion at the end of the step,
      ``omega^2 q = 1 - q'' - c q'`` for the unit step and ramp, from the entries of Phi
      (`free_response_matrix`, stable at critical damping).
    """
    omega, c = np.asarray(omega, dtype=float), np.asarray(c, dtype=float)
    if omega.shape != c.shape:
        omega, c = np.broadcast_arrays(omega, c)
    h = float(h)
    if (c < 0).any():  # negative damping (growing modes): the augmented exponential
        from specdyn.sam.formulas import second_order_matrices

        A, B = second_order_matrices(omega, c)
        _, gamma0, gamma1 = foh_coefficients(A, B, np.array([h]), expm=expm_stack)
        return gamma0[0, ..., 0], gamma1[0, ..., 0]
    if phi is None:
        from specdyn.sam.formulas import free_response_matrix

        phi = free_response_matrix(omega, c, h)[1::2]
    p12, p22 = phi
    s, p = -c * h, (omega * h) ** 2
    discriminant = 0.25 * s * s - p
    root = np.sqrt(np.abs(discriminant))
    real = discriminant >= 0
    # |z| of the eigenvalues: the slower one (real pair) or both (complex pair)
    fast = np.where(real, np.abs(0.5 * s) + root, np.sqrt(p))
    series = fast <= 1.0
    if series.all():  # the usual case (omega h, c h <= 1): the series alone
        d1, d2 = _divided_phi_series(s, p)
        return np.stack([h * h * d1, p12], axis=-1), np.stack([h * h * d2, h * d1], axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        slow = np.where(real, np.where(fast > 0, p / fast, 0.0), np.sqrt(p))
    d1, d2 = np.empty_like(s), np.empty_like(s)  # phi1[z1, z2], phi2[z1, z2]
    gap = fast - slow  # of a real pair; the motion form below needs only slow >= 1/2
    apart = ~series & real & (gap >= np.maximum(0.5, 0.2 * (fast + slow)))
    motion = ~series & ~apart
    if series.any():
        d1[series], d2[series] = _divided_phi_series(s[series], p[series])
    if apart.any():
        z1, z2 = -fast[apart], -slow[apart]  # real, negative (c >= 0)
        d1[apart] = (phi1(z1) - phi1(z2)) / (z1 - z2)
        d2[apart] = (phi2(z1) - phi2(z2)) / (z1 - z2)
    g0u, g1u = h * h * d1, h * h * d2
    g1v = h * d1
    if motion.any():
        w2 = omega[motion] ** 2
        g0u[motion] = (1.0 - p22[motion] - c[motion] * p12[motion]) / w2
        g1v[motion] = g0u[motion] / h
        g1u[motion] = (1.0 - c[motion] * g1v[motion] - p12[motion] / h) / w2
    return np.stack([g0u, p12], axis=-1), np.stack([g1u, g1v], axis=-1)


#: The terms of `_divided_phi_series`, and from how many oscillators its sums are numpy's
#: (below, Python's floats: the same operations, cheaper on a few values).
SERIES_TERMS = 20
SERIES_ARRAYS = 16


def _factorials(terms: int) -> tuple[tuple[float, float], ...]:
    """(j + 1)! and (j + 1)! (j + 2) for j = 1 .. `terms`, as floats."""
    out, factorial = [], 1.0
    for j in range(1, terms + 1):
        factorial *= j + 1
        out.append((factorial, factorial * (j + 2)))
    return tuple(out)


_FACTORIALS = _factorials(SERIES_TERMS)


def _divided_phi_series(s, p):
    """phi1[z1, z2] and phi2[z1, z2] for |z1|, |z2| <= 1 from s = z1 + z2, p = z1 z2:
    ``phi_k[z1, z2] = sum_{j>=1} h_{j-1} / (j + k)!`` with the complete symmetric sums
    ``h_j = s h_{j-1} - p h_{j-2}`` (h_0 = 1), whose size is at most j + 1 (20 terms: the
    rest below 1e-18, while phi1[z1, z2] > 1/4 and phi2[z1, z2] > 1/10 there)."""
    if s.size < SERIES_ARRAYS:  # the same sums in Python floats (identical round-off)
        d1, d2 = np.empty_like(s), np.empty_like(s)
        for i, (s_i, p_i) in enumerate(zip(s.ravel().tolist(), p.ravel().tolist())):
            previous, current, e1, e2 = 0.0, 1.0, 0.0, 0.0
            for first, second in _FACTORIALS:
                e1 += current / first
                e2 += current / second
                previous, current = current, s_i * current - p_i * previous
            d1.flat[i], d2.flat[i] = e1, e2
        return d1, d2
    previous, current = np.zeros_like(s), np.ones_like(s)  # h_{-1}, h_0
    d1, d2 = np.zeros_like(s), np.zeros_like(s)
    for first, second in _FACTORIALS:
        d1 += current / first
        d2 += current / second
        previous, current = current, s * current - p * previous
    return d1, d2


def group_steps(h: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.intp]]:
    """Distinct step lengths (within `STEP_GROUP_RTOL`) and the index of each step's group."""
    order = np.argsort(h)
    sorted_h = h[order]
    new_group = np.ones(h.size, dtype=bool)
    new_group[1:] = np.diff(sorted_h) > STEP_GROUP_RTOL * sorted_h[1:]
    group_of_sorted = np.cumsum(new_group) - 1
    representatives = sorted_h[new_group]
    index = np.empty(h.size, dtype=np.intp)
    index[order] = group_of_sorted
    return representatives, index


def propagate_piecewise_linear(A, B, x0, t, load_left, load_right, breakpoints):
    """The exact state at the times `t` for a force linear between breakpoints.

    Parameters
    ----------
    A : array (b, s, s)
        A batch of b independent systems (b = 1 for a single one).
    B : array (b, s, p)
    x0 : array (b, s)
        State at ``t[0]``.
    t : array (n_t,)
        Output times, increasing.
    load_left, load_right : callables ``times -> (b, p, len(times))``
        Left- and right-hand values of the force (they differ only at jumps).
    breakpoints : array or None
        Times at which the force has a kink or a jump; None means linear between `t`.

    Returns
    -------
    array (b, s, n_t)
    """
    grid = t
    if breakpoints is not None:
        inside = breakpoints[(breakpoints > t[0]) & (breakpoints < t[-1])]
        grid = np.union1d(t, inside)
    h = np.diff(grid)
    steps, step_index = group_steps(h)
    phi, gamma0, gamma1 = foh_coefficients(A, B, steps)
    start = load_right(grid[:-1])  # (b, p, n_intervals)
    end = load_left(grid[1:])
    # Input term of every interval, (n_intervals, b, s), a group of equal steps at a time
    # (never a per-step copy of the coefficients: memory stays that of the output)
    drive = np.empty((h.size,) + x0.shape, dtype=np.result_type(gamma0, start))
    for k in range(steps.size):
        where = np.flatnonzero(step_index == k)
        drive[where] = np.einsum("bsp,bpj->jbs", gamma0[k], start[..., where])
        drive[where] += np.einsum("bsp,bpj->jbs", gamma1[k], (end - start)[..., where])
    states = np.empty((grid.size, x0.shape[0], x0.shape[1]))
    states[0] = x0
    state = x0
    for j in range(h.size):
        state = np.einsum("bij,bj->bi", phi[step_index[j]], state) + drive[j]
        states[j + 1] = state
    keep = np.searchsorted(grid, t)
    return np.moveaxis(states[keep], 0, -1)
