"""Time-stepping references: classical fixed-step RK4 and `scipy.integrate.solve_ivp`."""

from __future__ import annotations

import numpy as np
import scipy.integrate
from numpy.typing import NDArray

from specdyn import kernels, method_options
from specdyn.response import Response
from specdyn.system import System


def _rk4_step(A, h, x, b_start, b_mid, b_end):
    """One classical Runge-Kutta step of ``x' = A x + b(t)`` (b at t, t + h/2, t + h)."""
    k1 = A @ x + b_start
    k2 = A @ (x + 0.5 * h * k1) + b_mid
    k3 = A @ (x + 0.5 * h * k2) + b_mid
    k4 = A @ (x + h * k3) + b_end
    return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


MAX_SUBSTEPS = method_options.MAX_SUBSTEPS
IVP_METHODS = method_options.IVP_METHODS
RK4_OPTIONS = method_options.RK4
RK45_OPTIONS = method_options.RK45


def solve_rk4(
    system: System,
    t: NDArray[np.float64],
    dt: float,
    load,
    u0: NDArray[np.float64],
    v0: NDArray[np.float64],
    *,
    substeps: int = 1,
) -> Response:
    """Classical fourth-order Runge-Kutta with the fixed step ``h = dt / substeps``.

    The force is evaluated at the stage times t, t + h/2, t + h: array samples linearly
    interpolated, a `PiecewiseLinear` or callable force exactly (the right-hand value at
    a jump). For a linear system one RK4 step is a fixed linear map of the state and the
    three stage forces; it is built once by applying the textbook step to identity
    matrices, and then the recursion runs over the steps.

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
    substeps : int
        RK4 steps per output interval (default 1).

    Returns
    -------
    Response
        u, v, a at `t`; ``info`` gives the step and the substeps.

    Raises
    ------
    ValueError
        For non-rational memory terms, or a system too large to make dense.

    Examples
    --------
    Called by ``specdyn.solve(..., method="rk4")``. Free vibration ``u0 cos(10 t)``; the
    error falls with the substeps:

    >>> import numpy as np, specdyn as sd
    >>> system, t = sd.System(1.0, 0.0, 100.0), np.linspace(0.0, 1.0, 21)
    >>> exact = 0.01 * np.cos(10.0)
    >>> for substeps in (1, 2):
    ...     res = sd.solve(system, t, np.zeros(21), u0=[0.01], method="rk4", substeps=substeps)
    ...     print(f"{abs(res.u[0, -1] - exact):.1e}")
    8.1e-06
    1.2e-06
    """
    A, B = system.state_matrices
    size = A.shape[0]
    h = dt / substeps
    n_steps = (t.size - 1) * substeps
    identity, zero = np.eye(size), np.zeros((size, size))
    # The RK4 step as x_next = R x + S0 b(t) + S1 b(t + h/2) + S2 b(t + h)
    R = _rk4_step(A, h, identity, zero, zero, zero)
    S0 = _rk4_step(A, h, zero, identity, zero, zero)
    S1 = _rk4_step(A, h, zero, zero, identity, zero)
    S2 = _rk4_step(A, h, zero, zero, zero, identity)
    half_steps = t[0] + 0.5 * h * np.arange(2 * n_steps + 1)
    b = B @ load.at(half_steps)  # (size, 2 n_steps + 1)
    drive = (S0 @ b[:, 0:-1:2] + S1 @ b[:, 1::2] + S2 @ b[:, 2::2]).T
    states = np.empty((t.size, size))
    state = kernels.initial_state(system, u0, v0)
    states[0] = state
    for j in range(n_steps):
        state = R @ state + drive[j]
        if (j + 1) % substeps == 0:
            states[(j + 1) // substeps] = state
    u, v, a = kernels.from_states(system, states.T, load.at(t))
    return Response(t, u, v, a, "rk4", {"dt": dt, "step": h, "substeps": substeps})


def solve_rk45(
    system: System,
    t: NDArray[np.float64],
    dt: float,
    load,
    u0: NDArray[np.float64],
    v0: NDArray[np.float64],
    *,
    rtol: float = 1e-8,
    atol: float = 1e-12,
    ivp_method: str = "RK45",
) -> Response:
    """`scipy.integrate.solve_ivp` on the first-order form ``x' = A x + B f(t)``.

    Array samples are linearly interpolated; a `PiecewiseLinear` or callable force is
    evaluated exactly. The integration restarts at every jump of a `PiecewiseLinear`
    force, so that no step straddles a discontinuity.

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
    rtol, atol : float
        Tolerances passed to `solve_ivp` (defaults 1e-8 and 1e-12).
    ivp_method : str
        The `solve_ivp` method ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA").

    Returns
    -------
    Response
        u, v, a at `t`; ``info`` gives the tolerances and the method.

    Raises
    ------
    ValueError
        For non-rational memory terms, or a system too large to make dense.
    RuntimeError
        If `solve_ivp` fails.

    Examples
    --------
    Called by ``specdyn.solve(..., method="rk45")``. Free vibration ``u0 cos(10 t)``:

    >>> import numpy as np, specdyn as sd
    >>> t = np.linspace(0.0, 1.0, 21)
    >>> res = sd.solve(sd.System(1.0, 0.0, 100.0), t, np.zeros(21), u0=[0.01], method="rk45",
    ...                rtol=1e-10, atol=1e-14)
    >>> bool(abs(res.u[0, -1] - 0.01 * np.cos(10.0)) < 1e-10)
    True
    """
    A, B = system.state_matrices
    jumps = getattr(load, "jumps", np.empty(0))
    edges = np.concatenate([[t[0]], jumps[(jumps > t[0]) & (jumps < t[-1])], [t[-1]]])
    state = kernels.initial_state(system, u0, v0)
    pieces = []
    for start, end in zip(edges[:-1], edges[1:]):

        def rhs(time, x, end=end):
            value = load.left([time]) if time >= end else load.at([time])
            return A @ x + B @ value[:, 0]

        last = end == t[-1]
        inside = (t >= start) & ((t <= end) if last else (t < end))
        # Always stop at `end` too, to carry the state across the jump.
        stops = t[inside] if last else np.append(t[inside], end)
        result = scipy.integrate.solve_ivp(
            rhs, (start, end), state, method=ivp_method, t_eval=stops, rtol=rtol, atol=atol
        )
        if not result.success:
            raise RuntimeError(f"solve_ivp failed: {result.message}")
        pieces.append(result.y[:, : np.count_nonzero(inside)])
        state = result.y[:, -1]
    states = np.concatenate(pieces, axis=1)
    u, v, a = kernels.from_states(system, states, load.at(t))
    info = {"rtol": rtol, "atol": atol, "ivp_method": ivp_method}
    return Response(t, u, v, a, "rk45", info)
