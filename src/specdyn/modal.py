"""Exact modal superposition in the time domain (the paper's "exact analytical" reference)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from specdyn import kernels, method_options
from specdyn._exact import propagate_piecewise_linear
from specdyn.loads import held_piecewise_linear
from specdyn.response import Response
from specdyn.system import System

OPTIONS = method_options.MODAL


def solve_modal(
    system: System,
    t: NDArray[np.float64],
    dt: float,
    load,
    u0: NDArray[np.float64],
    v0: NDArray[np.float64],
    *,
    interpolation: str | None = None,
) -> Response:
    """Exact response by superposition of the classical normal modes.

    Each modal equation ``q'' + c_k q' + omega_k^2 q = phi_k^T f(t)`` is integrated exactly
    over every interval on which the force is linear (matrix exponential of the mode's
    2x2 state matrix), so every kind of mode is exact: under-, critically and over-damped,
    undamped and rigid-body.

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
        ``"exact"`` (the default for a `PiecewiseLinear` load): the load itself, with its
        breakpoints and jumps anywhere; ``"foh"`` (the default for array samples and
        callables, sampled at `t`): straight lines between samples, the reading of
        ``scipy.signal.lsim(interp=True)``; ``"zoh"``: each sample held until the next.


    Returns
    -------
    Response
        u, v, a at `t`; ``info`` says the reading.

    Raises
    ------
    ValueError
        If the damping is not classical (use "sam" or "statespace").

    Examples
    --------
    Called by ``specdyn.solve(..., method="modal")``. Free vibration ``u0 cos(10 t)``:

    >>> import numpy as np, specdyn as sd
    >>> t = np.linspace(0.0, 1.0, 21)
    >>> res = sd.solve(sd.System(1.0, 0.0, 100.0), t, np.zeros(21), u0=[0.01], method="modal")
    >>> round(float(res.u[0, -1]), 12), round(0.01 * float(np.cos(10.0)), 12)
    (-0.008390715291, -0.008390715291)
    """
    kernels.refuse_memory(system, "modal")
    modes = system.modes
    if not modes.classical:
        raise ValueError(
            "method 'modal' needs classical damping (a diagonal modal damping Phi^T C Phi); this `system` "
            "is not classically damped: use method 'sam' or 'statespace'"
        )
    shapes = modes.shapes
    n_modes = shapes.shape[1]
    A = np.zeros((n_modes, 2, 2))
    A[:, 0, 1] = 1.0
    A[:, 1, 0] = -(modes.omega**2)
    A[:, 1, 1] = -np.diag(modes.modal_damping)
    B = np.zeros((n_modes, 2, 1))
    B[:, 1, 0] = 1.0
    x0 = np.stack([shapes.T @ (system.M @ u0), shapes.T @ (system.M @ v0)], axis=1)
    linear, interpolation = held_piecewise_linear(load, t, interpolation)

    def modal_force(values):
        return (shapes.T @ values)[:, np.newaxis, :]

    states = propagate_piecewise_linear(
        A,
        B,
        x0,
        t,
        lambda times: modal_force(linear.left(times)),
        lambda times: modal_force(linear.at(times)),
        linear.breakpoints,
    )
    q, q_dot = states[:, 0, :], states[:, 1, :]
    f = linear.at(t)
    u, v = shapes @ q, shapes @ q_dot
    # the modal equations of motion at the samples: q'' = phi^T f - c q' - omega^2 q
    q_ddot = shapes.T @ f + A[:, 1, 1, None] * q_dot + A[:, 1, 0, None] * q
    a = shapes @ q_ddot
    if system.static_correction is not None:
        u += system.static_correction(f)  # the quasi-static response of the modes left out
    info = {
        "interpolation": interpolation,
        "natural_frequencies": modes.omega,
        "modes": system.truncation,
    }
    return Response(t, u, v, a, "modal", info)
