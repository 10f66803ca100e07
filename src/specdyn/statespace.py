"""Exact discretisation of the first-order form with the matrix exponential."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from specdyn import kernels, method_options
from specdyn._exact import propagate_piecewise_linear
from specdyn.loads import held_piecewise_linear
from specdyn.response import Response
from specdyn.system import System

OPTIONS = method_options.STATESPACE


def solve_statespace(
    system: System,
    t: NDArray[np.float64],
    dt: float,
    load,
    u0: NDArray[np.float64],
    v0: NDArray[np.float64],
    *,
    interpolation: str | None = None,
) -> Response:
    """Exact response of ``x' = A x + B f`` for any damping, by matrix exponentials.

    Rational memory terms (Maxwell, Hysteretic) are in the state: one internal variable per
    Maxwell branch (see `specdyn.System.state_matrices`); non-rational ones are refused.

    Over each interval on which the force is linear the state advances by
    ``Phi x + Gamma0 f_a + Gamma1 (f_b - f_a)``, all from one matrix exponential of an
    augmented matrix (the discretisation behind ``scipy.signal.lsim``); the input terms of
    all intervals are computed at once, then the recursion runs.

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
    interpolation : {"foh", "zoh", "exact"}, optional
        ``"foh"``: straight lines between samples (the default for arrays and callables);
        ``"zoh"``: each sample held; ``"exact"``: a `PiecewiseLinear` force with its
        breakpoints anywhere (the default for one).

    Returns
    -------
    Response
        u, v, a at `t`; ``info`` says the reading.

    Raises
    ------
    ValueError
        For non-rational memory terms, or a system too large to make dense.

    Examples
    --------
    Called by ``specdyn.solve(..., method="statespace")``. A step of 1 N from rest on an
    undamped oscillator: ``u = (1 - cos 10 t) / 100``.

    >>> import numpy as np, specdyn as sd
    >>> t = np.linspace(0.0, 1.0, 21)
    >>> res = sd.solve(sd.System(1.0, 0.0, 100.0), t, np.ones(21), method="statespace")
    >>> round(float(res.u[0, -1]), 12), round(float(1 - np.cos(10.0)) / 100, 12)
    (0.018390715291, 0.018390715291)
    """
    linear, interpolation = held_piecewise_linear(load, t, interpolation)
    A, B = system.state_matrices
    x0 = kernels.initial_state(system, u0, v0)[np.newaxis, :]
    states = propagate_piecewise_linear(
        A[np.newaxis],
        B[np.newaxis],
        x0,
        t,
        lambda times: linear.left(times)[np.newaxis],
        lambda times: linear.at(times)[np.newaxis],
        linear.breakpoints,
    )[0]
    u, v, a = kernels.from_states(system, states, load.at(t))
    return Response(t, u, v, a, "statespace", {"interpolation": interpolation})
