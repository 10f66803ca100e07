"""One entry point, `solve`, and the registry of methods behind it."""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
from numpy.typing import ArrayLike

from specdyn import _validation as check
from specdyn._info import standard_info
from specdyn.lazy import is_dask_array, solve_lazy
from specdyn.loads import as_load
from specdyn.methods import METHODS as METHODS  # re-exported: specdyn.solve.METHODS
from specdyn.methods import Method, Problem, method_named
from specdyn.model_protocol import SolvesItself
from specdyn.response import Response
from specdyn.response_peaks import between_samples
from specdyn.system import System


def method_options(method: str | Method) -> tuple[str, ...]:
    """The names of the options that `method` takes."""
    return method_named(method).option_names


def solve(
    system: System,
    t: ArrayLike,
    force: object,
    u0: ArrayLike | None = None,
    v0: ArrayLike | None = None,
    *,
    method: str | Method = "sam",
    dofs=None,
    supports=None,
    **options,
) -> Response:
    """Response of ``M u'' + C u' + K u = f(t)`` with ``u(t[0]) = u0``, ``u'(t[0]) = v0``.

    Parameters
    ----------
    system : System
        The matrices M, C, K.
    t : array_like (n_t,)
        Equally spaced output times; the initial conditions hold at ``t[0]``.
    force : array_like (n_dof, n_t), PiecewiseLinear, or callable
        Samples at `t` (shape (n_t,) for one dof), an exact piecewise-linear force, or
        ``f(times) -> (n_dof, len(times))``. A batch of load cases: (batch, n_dof, n_t);
        the response arrays are then (batch, n_dof, n_t), each case equal to solving it
        alone (the SAM solves the batch in one vectorised pass). A ``dask.array`` batch
        (chunked along the batch) gives lazy dask arrays u, v, a with the same chunks,
        computed chunk by chunk on any dask scheduler (see `specdyn.lazy`).
    u0, v0 : array_like (n_dof,), optional
        Initial displacement and velocity (zeros by default); (batch, n_dof) for a batch.
    method : {"sam", "modal", "statespace", "rk4", "rk45", "newmark"} or Method
        A name in `specdyn.METHODS` or a `specdyn.methods.Method` (its options and
        capabilities declared once). ``"sam"``: the FFT-based spectral analysis method of
        Lee, Kim & Cho (2005), for any
        viscous damping; ``"modal"``: exact modal superposition (classical damping);
        ``"statespace"``: exact matrix-exponential discretisation (any damping);
        ``"rk4"``: fixed-step Runge-Kutta; ``"rk45"``: `scipy.integrate.solve_ivp`;
        ``"newmark"``: Newmark-beta (average acceleration by default).
    dofs : sequence of int, optional
        0-based dofs to return (all by default); the SAM then computes only those.
    supports : mapping of int to array_like (n_t,) or SupportMotion, optional
        Multi-support excitation (give ``force=None``): 0-based support dof of the full
        `system` -> its absolute acceleration at `t` (or a `specdyn.SupportMotion`). The
        response is then that of the other (free) dofs: ``u``, ``v``, ``a`` their dynamic
        part relative to the quasi-static motion ``R d_s`` (``R = -K_ff^-1 K_fs``), and
        ``response.total("u")`` their total motion; exact for the accelerations read by
        `interpolation` 'foh' (default) or 'zoh', damping forces of the support velocities
        included (see `specdyn.supports`). `u0`, `v0` are then the free dofs' total ones.
    **options
        Options of the method, each checked before it runs: ``"sam"``: `interpolation`
        (trig, zoh, foh, exact), `pad`, `jump_average`, `fft_workers` (see
        `specdyn.sam.solve_sam`); ``"modal"``, ``"statespace"``: `interpolation` (foh, zoh,
        exact; see `specdyn.modal.solve_modal`, `specdyn.statespace.solve_statespace`);
        ``"rk4"``: `substeps`; ``"rk45"``: `rtol`, `atol`, `ivp_method` (see
        `specdyn.runge_kutta`); ``"newmark"``: `beta`, `gamma` (see
        `specdyn.newmark.solve_newmark`).

    Returns
    -------
    Response
        With ``info`` holding, for every method, ``method``, ``interpolation`` (None for
        the time-steppers that take none), ``n_t``, ``dt`` and ``dofs`` (0-based, the rows
        returned), and each method's own keys (see its documentation).

    Raises
    ------
    ValueError
        For an unknown method, or inputs of the wrong shape, non-finite, or a `t` that is
        not equally spaced.
    TypeError
        For an option the method does not take.

    References
    ----------
    U. Lee, S. Kim, J. Cho, "Dynamic analysis of the linear discrete dynamic systems
    subjected to the initial conditions by using an FFT-based spectral analysis method",
    J. Sound Vib. 288 (2005) 293-306.

    Examples
    --------
    >>> import numpy as np, specdyn as sd
    >>> system = sd.System(1.0, 0.1, 4.0)
    >>> t = np.linspace(0.0, 10.0, 256, endpoint=False)
    >>> res = sd.solve(system, t, np.zeros(256), u0=[1.0])
    >>> bool(abs(res.u[0, 0] - 1.0) < 1e-12)
    True
    """
    if not isinstance(system, System):
        if isinstance(system, SolvesItself):  # a model known by its D(s) (a Frame)
            return system.solve_with(solve, t, force, u0, v0, method=method, dofs=dofs, **options)
        raise TypeError(
            "`system` must be a specdyn.System or a model that solves itself (a Frame: "
            f"specdyn.model_protocol.SolvesItself); got {type(system).__name__}"
        )
    chosen = method_named(method)
    method = chosen.name
    if supports is not None:
        from specdyn.supports import solve_from_solve

        return _standardised(
            solve_from_solve(system, t, force, u0, v0, method, dofs, supports, options)
        )
    options = chosen.validated(options)
    if is_dask_array(force):
        lazy = solve_lazy(
            system, t, force, u0, v0, method=method, dofs=dofs, options=options, solve=solve
        )
        return _standardised(
            lazy.with_between("a lazy (dask) batch: compute it first, then solve per case")
        )
    times, dt = check.time_grid(t)
    _warn_if_the_step_is_long(system, dt, method)
    load = as_load(force, system.n_dof, times)
    batch = getattr(load, "batch", None)
    initial_u = check.initial_vector(u0, "u0", system.n_dof, batch)
    initial_v = check.initial_vector(v0, "v0", system.n_dof, batch)
    rows = check.output_dofs(dofs, system.n_dof)
    problem = Problem(times, dt, load, initial_u, initial_v, rows)
    response = chosen.run(system, problem, options)
    common = {
        "method": method,
        "interpolation": response.info.get("interpolation", options.get("interpolation")),
        "n_t": times.size,
        "dt": dt,
        "dofs": np.arange(system.n_dof) if rows is None else rows,
        "batch": response.batch,
    }
    info = standard_info(
        {**common, **{key: value for key, value in response.info.items() if key not in common}}
    )
    # what `Response.peaks` needs to continue the response between its samples
    between = between_samples(
        response,
        info,
        system,
        load,
        method,
        options,
        rows is None,
        force,
        initial=(initial_u, initial_v),
        solve=solve,
    )
    return Response(response.t, response.u, response.v, response.a, response.method, info, between)


def _standardised(response: Response) -> Response:
    """`response` with its info in the one schema of every path (`specdyn._info`)."""
    return dataclasses.replace(response, info=standard_info(response.info))


def _warn_if_the_step_is_long(system: System, dt: float, method: str) -> None:
    """A `LongStepWarning` when `dt` is longer than every natural period of `system` (the
    same rule as `specdyn spectrum` and `specdyn solve`): rarely meant. Where the modes
    would be computed for this warning alone (a large model solved by a time-stepper), it
    is not checked."""
    if method not in ("sam", "modal") and (system.sparse or system.n_dof > 500):
        return
    omega = system.natural_frequencies
    elastic = omega[omega > 0]
    message = check.long_step(dt, 2 * np.pi / elastic.min()) if elastic.size else None
    if message is not None:
        warnings.warn(message, check.LongStepWarning, stacklevel=3)
