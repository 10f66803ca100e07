"""Newmark-beta time stepping, as structural engineers (and OpenSees users) run it."""

from __future__ import annotations

import warnings

import numpy as np
import scipy.linalg
import scipy.sparse
import scipy.sparse.linalg
from numpy.typing import NDArray

from specdyn import kernels, method_options
from specdyn.response import Response
from specdyn.system import System


def _step_constants(M, C, dt, beta, gamma):
    """Chopra, Dynamics of Structures, Table 5.4.2 (in matrix form): a1, a2, a3."""
    a1 = M / (beta * dt**2) + C * (gamma / (beta * dt))
    a2 = M / (beta * dt) + C * (gamma / beta - 1.0)
    a3 = M * (1.0 / (2 * beta) - 1.0) + C * (dt * (gamma / (2 * beta) - 1.0))
    return a1, a2, a3


def _advance(solve, a1, a2, a3, p_next, u, v, a, dt, beta, gamma):
    """One step of Table 5.4.2: from (u, v, a) at t_i to t_{i+1}, with p_{i+1}."""
    p_hat = p_next + a1 @ u + a2 @ v + a3 @ a  # 2.1
    u_next = solve(p_hat)  # 2.2: k_hat u = p_hat
    du = u_next - u
    v_next = (gamma / (beta * dt)) * du + (1 - gamma / beta) * v + dt * (1 - gamma / (2 * beta)) * a
    a_next = du / (beta * dt**2) - v / (beta * dt) - (1 / (2 * beta) - 1) * a  # 2.3, 2.4
    return u_next, v_next, a_next


OPTIONS = method_options.NEWMARK


def highest_frequency(system: System) -> float:
    """The largest natural frequency (rad/s) of the full M, K that Newmark integrates."""
    n = system.n_dof
    if not system.sparse or n <= 2:
        M, _, K = system.dense("the Newmark stability limit")
        value = scipy.linalg.eigh(K, M, eigvals_only=True, subset_by_index=[n - 1, n - 1])[0]
    else:
        M, K = system.M, system.K
        diagonal = M.diagonal()
        if M.count_nonzero() == np.count_nonzero(diagonal):  # lumped: D^-1/2 K D^-1/2
            scale = scipy.sparse.diags(1.0 / np.sqrt(diagonal))
            value = scipy.sparse.linalg.eigsh(
                scale @ K @ scale, k=1, which="LA", tol=1e-10, return_eigenvectors=False
            )[0]
        else:
            value = scipy.sparse.linalg.eigsh(
                K.tocsc(), k=1, M=M.tocsc(), which="LA", tol=1e-10, return_eigenvectors=False
            )[0]
    return float(np.sqrt(max(value, 0.0)))


def check_stability(system: System, dt: float, beta: float, gamma: float, allow: bool) -> None:
    """Refuse (or with `allow` warn about) Newmark parameters that let the response grow.

    ``2 beta >= gamma >= 1/2`` is unconditionally stable. ``gamma < 1/2`` grows at every
    step (negative numerical damping). ``beta < gamma / 2`` is stable only for
    ``dt * omega_max <= 1 / sqrt(gamma / 2 - beta)`` (the undamped limit; damping only
    raises it), warned within the limit and refused past it.
    """
    name = f"Newmark's method with beta = {beta:.6g}, gamma = {gamma:.6g}"
    escape = (
        "; or allow_unstable=True to run it anyway (in a model file: [analysis] "
        "allow_unstable = true)"
    )
    if gamma == 0.5:
        stable = "beta = 1/4 (average acceleration: unconditionally stable)"
    else:
        stable = f"beta >= gamma / 2 = {gamma / 2:.6g} (unconditionally stable for this gamma)"
    if gamma < 0.5:
        message = (
            f"`gamma` = {gamma:.6g} < 1/2: {name} adds negative numerical damping and "
            "grows at every step; use gamma >= 1/2 (1/2: no numerical damping)"
        )
        if not allow:
            raise ValueError(message + escape)
        warnings.warn(message, RuntimeWarning, stacklevel=4)
        return
    if 2 * beta >= gamma:
        return
    limit = 1.0 / np.sqrt(gamma / 2 - beta)
    omega_max = highest_frequency(system)
    ratio = dt * omega_max
    if ratio > limit:
        message = (
            f"`dt` = {dt:.6g} is past the stability limit of {name}: dt * omega_max = "
            f"{ratio:.4g} > {limit:.4g} (omega_max = {omega_max:.6g} rad/s); use dt <= "
            f"{limit / omega_max:.4g}, or {stable}"
        )
        if not allow:
            raise ValueError(message + escape)
    else:
        message = (
            f"{name} (beta < gamma / 2) is only conditionally stable: dt * omega_max = "
            f"{ratio:.4g} here, the limit is {limit:.4g}; {stable}"
        )
    warnings.warn(message, RuntimeWarning, stacklevel=4)


def solve_newmark(
    system: System,
    t: NDArray[np.float64],
    dt: float,
    load,
    u0: NDArray[np.float64],
    v0: NDArray[np.float64],
    *,
    beta: float = 0.25,
    gamma: float = 0.5,
    allow_unstable: bool = False,
) -> Response:
    """Newmark's method with the step dt of `t` (Chopra's Table 5.4.2, in matrix form).

    The default ``beta = 1/4, gamma = 1/2`` is the average-acceleration method
    (unconditionally stable, second-order accurate); ``beta = 1/6`` is linear acceleration.
    The initial acceleration comes from the equation of motion, and the force is taken at
    the samples (the right-hand value at a jump). It integrates the full M, C, K (sparse
    ones with a sparse factorisation), whatever modes a truncated `System` keeps.

    Parameters
    ----------
    system : System
        The model.
    t : ndarray (n_t,)
        Equally spaced times; the initial conditions hold at ``t[0]``.
    dt : float
        The step of `t`.
    load : object
        The load as `specdyn.solve` wraps it (`specdyn.loads`: samples, a callable, a
        `PiecewiseLinear`).
    u0, v0 : ndarray (n_dof,)
        Initial displacement and velocity.
    beta, gamma : float
        Newmark's parameters (beta > 0, gamma >= 0). ``2 beta >= gamma >= 1/2`` is
        unconditionally stable; ``beta < gamma / 2`` (linear acceleration) is warned, and
        refused when ``dt * omega_max > 1 / sqrt(gamma / 2 - beta)`` (the response would
        grow without bound); ``gamma < 1/2`` is refused.
    allow_unstable : bool
        Run refused parameters anyway (with a RuntimeWarning), e.g. to study instability.


    Returns
    -------
    Response
        u, v, a at `t`.

    Raises
    ------
    ValueError
        For ``gamma < 1/2``, or a step past the stability limit, without `allow_unstable`.

    Examples
    --------
    Called by ``specdyn.solve(..., method="newmark")``. Undamped free vibration: average
    acceleration keeps the amplitude and lengthens the period, ``omega_bar dt = 2
    arctan(omega dt / 2)`` (Chopra, section 5.5):

    >>> import numpy as np, specdyn as sd
    >>> t = np.linspace(0.0, 1.0, 21)
    >>> res = sd.solve(sd.System(1.0, 0.0, 100.0), t, np.zeros(21), u0=[0.01], method="newmark")
    >>> omega_bar = 2 * np.arctan(10.0 * 0.05 / 2) / 0.05
    >>> round(float(res.u[0, -1]), 12), round(0.01 * float(np.cos(omega_bar * 1.0)), 12)
    (-0.009307387139, -0.009307387139)
    """
    kernels.refuse_memory(system, "newmark")
    check_stability(system, dt, beta, gamma, allow_unstable)
    M, C, K = system.M, system.C, system.K
    f = load.at(t)
    sparse = scipy.sparse.issparse(M)
    a1, a2, a3 = _step_constants(M, C, dt, beta, gamma)
    k_hat = K + a1
    if sparse:
        solve = scipy.sparse.linalg.splu(scipy.sparse.csc_matrix(k_hat)).solve
        a0 = scipy.sparse.linalg.spsolve(scipy.sparse.csc_matrix(M), f[:, 0] - C @ v0 - K @ u0)
    else:
        factor = scipy.linalg.lu_factor(k_hat)
        solve = lambda rhs: scipy.linalg.lu_solve(factor, rhs)  # noqa: E731
        a0 = np.linalg.solve(M, f[:, 0] - C @ v0 - K @ u0)  # 1.1
    n = system.n_dof
    u, v, a = (np.empty((n, t.size)) for _ in range(3))
    u[:, 0], v[:, 0], a[:, 0] = u0, v0, a0
    if sparse:
        for i in range(t.size - 1):
            u[:, i + 1], v[:, i + 1], a[:, i + 1] = _advance(
                solve, a1, a2, a3, f[:, i + 1], u[:, i], v[:, i], a[:, i], dt, beta, gamma
            )
    else:
        # For a linear system one step is a fixed linear map of (u, v, a) and p_{i+1}: build
        # it once by applying the step of Table 5.4.2 to identity matrices, then recurse.
        eye, zero = np.eye(n), np.zeros((n, n))
        columns = [
            _advance(solve, a1, a2, a3, *x, dt, beta, gamma)
            for x in (
                (zero, eye, zero, zero),
                (zero, zero, eye, zero),
                (zero, zero, zero, eye),
                (eye, zero, zero, zero),
            )
        ]
        # state x = [u; v; a]: x_next = R x + S p_next
        R = np.block([[columns[j][i] for j in range(3)] for i in range(3)])
        S = np.vstack([columns[3][i] for i in range(3)])
        drive = (S @ f[:, 1:]).T
        states = np.empty((t.size, 3 * n))
        state = np.concatenate([u0, v0, a0])
        states[0] = state
        for i in range(t.size - 1):
            state = R @ state + drive[i]
            states[i + 1] = state
        u, v, a = states[:, :n].T, states[:, n : 2 * n].T, states[:, 2 * n :].T
    info = {"dt": dt, "beta": beta, "gamma": gamma}
    return Response(t, u, v, a, "newmark", info)
