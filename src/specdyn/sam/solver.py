"""The SAM solver: the per-load steps in the paper's order, on the cached plans.

1. Eq. (31a): the rfft of the force (of the dofs that carry one).
2. Eq. (32)-(35), (38)-(39): modal forces and the periodic part bin by bin, by the plan's
   1/D(w_n) (trig) or hold multipliers.
3. Eq. (45)-(46), (57)-(60): the transient from the initial conditions still to be met.
4. Eq. (36), (62): inverse FFTs of u and v; a from the equation of motion.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from specdyn import method_options
from specdyn._blas import matmul_new
from specdyn._errors import DefectiveFormError
from specdyn._plans import plans_of
from specdyn.loads import PiecewiseLinear, default_reading, padded_samples
from specdyn.refined_peaks import ReducedForce
from specdyn.response import Response
from specdyn.sam.first_order import add_first_order
from specdyn.sam.grid import Grid
from specdyn.sam.modes import modal_forms
from specdyn.sam.plans import first_order_plan, second_order_plan
from specdyn.sam.second_order import add_second_order
from specdyn.sam.spectrum import Spectrum
from specdyn.sam.window import solve_window
from specdyn.statespace import solve_statespace
from specdyn.system import System

INTERPOLATIONS = method_options.SAM_INTERPOLATIONS
#: `pad` may be at most this many times the number of samples.
MAX_PAD_FACTOR = 4
#: A batch of load cases is solved in chunks whose spectra take about this many bytes.
CHUNK_BYTES = 2**22
#: From this many dofs a classical system's acceleration comes from the modal equation of
#: motion (one product with the mode shapes and one more inverse FFT) instead of the
#: physical one (three n x n products at the samples).
MODAL_ACCELERATION_DOFS = 64
#: A truncated model's static correction for a force on at most this many dofs is made
#: from the correction's columns at those dofs (kept per model) by one product.
STATIC_CORRECTION_COLUMNS = 64


OPTIONS = method_options.SAM


def plans_for(system: System, n: int, dt: float, interpolation: str):
    """The modal forms of `system` and its plans on the grid (n, dt) for `interpolation`,
    from the plan cache (built on the first call)."""
    plans = plans_of(system)
    second, first = plans.get(("modal forms",), lambda: modal_forms(system))
    grid = plans.get((n, dt, "grid"), lambda: Grid.build(n, dt))
    reading = "holds" if interpolation in ("foh", "exact") else interpolation  # foh = exact

    def build():
        return (
            None if second is None else second_order_plan(second, grid, reading),
            None if first is None else first_order_plan(first, grid, reading),
        )

    second_plan, first_plan = plans.get((n, dt, reading), build)
    return grid, (second, second_plan), (first, first_plan)


def solve_sam(
    system: System,
    t: NDArray[np.float64],
    dt: float,
    load,
    u0: NDArray[np.float64],
    v0: NDArray[np.float64],
    *,
    dofs=None,
    interpolation: str | None = None,
    pad: int = 0,
    jump_average: bool = False,
    fft_workers: int | None = None,
) -> Response:
    """The spectral analysis method (SAM): the paper's, for any viscous damping and mode.

    What ``sd.solve(..., method="sam")`` calls once it has checked and wrapped its inputs.

    Parameters
    ----------
    system : System
        The model.
    t : ndarray (n_t,)
        Equally spaced times; the initial conditions hold at ``t[0]``.
    dt : float
        The step of `t`.
    load : object
        The load as `specdyn.solve` wraps it (`specdyn.loads.as_load`: samples, a
        callable, a `PiecewiseLinear`).
    u0, v0 : ndarray (n_dof,) or (batch, n_dof)
        Initial displacement and velocity.
    dofs : sequence of int, optional
        0-based dofs to return (all by default).
    interpolation : {"foh", "zoh", "trig", "exact"}, optional
        How the force is read between samples: ``"foh"`` / ``"zoh"``, linear / held
        constant between samples (the readings of ``scipy.signal.lsim``; ``"foh"`` is the
        default for samples and callables, as for every method); ``"trig"``, the samples'
        real trigonometric interpolant (the paper's); ``"exact"``, a `PiecewiseLinear`
        force itself (breakpoints and jumps anywhere; the default for one).
    pad : int
        ``"trig"`` only: append `pad` samples (at most 4 n_t) in which the force returns
        smoothly (a half-cosine) from its last value to its first, and solve over the longer
        period. The interpolant then has no jump at the period's end to ring into the
        response; the result is still exact for the interpolant of the padded record.
    jump_average : bool
        ``"trig"`` only: at a sample that falls on a jump of a `PiecewiseLinear` force, use
        the mean of the values before and after the jump (where a Fourier series converges)
        instead of the later value.
    fft_workers : int, optional
        Threads for `scipy.fft` (default: one). Formerly `workers` (still taken, with a
        FutureWarning, for one release).

    Returns
    -------
    Response
        ``info`` adds ``N`` and ``period`` (of the padded record), ``pad``,
        ``natural_frequencies``, ``damping_ratios``, ``classical`` and ``modes``. Its
        `between`, for some rows of a truncated model read by 'foh' or 'zoh', is what
        their peaks between samples need of the force (a
        `specdyn.refined_peaks.ReducedForce`: the modal forces and the static correction
        formed here), which `specdyn.solve` replaces by the continuation itself.

    Raises
    ------
    ValueError
        If the first-order form is (nearly) defective (use method 'statespace'), `pad` or
        `jump_average` is given with another interpolation than 'trig' or for a system with
        non-rational memory terms, or 'exact' is asked
        for a load that is not a `PiecewiseLinear`.

    Notes
    -----
    Period ``T = n_t dt``. With ``"trig"``, ``"zoh"`` and ``"foh"`` a `PiecewiseLinear` or
    callable force is used at the samples (the right-hand value at a jump). Velocity comes
    from the spectra; acceleration from the equation of motion at the samples (in modal
    coordinates, through the spectra, when only some dofs are asked for or the modes are
    truncated). A batch of forces (B, n_dof, n_t) is solved in one vectorised pass.

    Examples
    --------
    Free vibration from u0 = 1 of ``u'' + 100 u = 0``: ``u = cos(10 t)`` at every sample.

    >>> import numpy as np, specdyn as sd
    >>> from specdyn.loads import as_load
    >>> t = np.arange(64) * 0.05
    >>> load = as_load(np.zeros((1, 64)), 1, t)
    >>> res = solve_sam(sd.System(1.0, 0.0, 100.0), t, 0.05, load, np.ones(1), np.zeros(1))
    >>> bool(np.abs(res.u[0] - np.cos(10 * t)).max() < 1e-12)
    True
    """
    if interpolation is None:
        interpolation = default_reading(load)
    exact_load = _exact_load(load, interpolation)
    if not system.rational:
        if pad or jump_average:
            raise ValueError(
                "`pad` and `jump_average` apply to rational systems only (viscous, Maxwell, "
                "Hysteretic terms); this system has non-rational memory terms, solved on "
                "the general path, which takes neither"
            )
        return _solve_non_rational(system, t, dt, load, u0, v0, dofs, interpolation, fft_workers)
    if pad > MAX_PAD_FACTOR * t.size:
        raise ValueError(
            f"`pad` must be a whole number from 0 to {MAX_PAD_FACTOR * t.size} "
            f"({MAX_PAD_FACTOR} times the samples); got {pad!r}"
        )
    if (pad or jump_average) and interpolation != "trig":
        raise ValueError("`pad` and `jump_average` apply to `interpolation` 'trig' only")
    n_out = t.size
    f = load.at(t)
    if jump_average and isinstance(load, PiecewiseLinear):
        f = 0.5 * (f + load.left(t))
    batched = f.ndim == 3
    f = f if batched else f[np.newaxis]
    u0, v0 = np.atleast_2d(u0), np.atleast_2d(v0)
    if pad:
        f = padded_samples(f, pad)
        t = t[0] + dt * np.arange(n_out + pad)
    out = np.arange(system.n_dof) if dofs is None else np.asarray(dofs)
    grid, (second, second_plan), (first, first_plan) = plans_for(system, t.size, dt, interpolation)
    # Eq. (57c, d) use Phi^-1 = Phi^T M: the modal initial conditions need M u0, M v0
    mu0, mv0 = (system.M @ u0.T).T, (system.M @ v0.T).T  # small: (n, n) @ (n, batch)
    shapes = system.modes.shapes
    # for records loaded on more dofs than modes (once per model: M Phi is n x n x m)
    basis = (shapes, plans_of(system).get(("mass times shapes",), lambda: _times(system.M, shapes)))
    # a batch goes through in chunks of about CHUNK_BYTES of spectra, which stay in cache
    chunk = max(1, CHUNK_BYTES // (16 * f.shape[1] * t.size))
    if chunk < f.shape[0]:
        # u and v of every case in one array, which each chunk's inverse FFT writes into
        states = np.empty((f.shape[0], 2, out.size, n_out))
        u, velocity = states[:, 0], states[:, 1]
        acceleration = np.empty((f.shape[0], out.size, n_out))
    carried = np.zeros(system.n_dof, dtype=bool)  # the dofs that carry a force, any case
    keep = _keeps_reduced_force(system, load, interpolation, out)
    modal_samples = []  # Phi^T f of each chunk (m, cases, n_t), for the peaks between samples
    for start in range(0, f.shape[0], chunk):
        cases = slice(start, start + chunk)
        spectrum = Spectrum(grid, t, f[cases], interpolation, exact_load, out, fft_workers, basis)
        carried[spectrum.loaded] = True
        if keep:
            modal_samples.append(_modal_samples(spectrum, shapes, f[cases]))
        if system.truncated or system.memory:
            # the physical equation of motion needs every mode (or the internal variables)
            spectrum.a_needed = True
        spectrum.drop_force_after_second_order = first is None
        if first is None and system.n_dof >= MODAL_ACCELERATION_DOFS:
            # a from the modal equation of motion (one product with the mode shapes)
            # rather than the physical one (three n x n products)
            spectrum.a_needed = True
        if second is not None:
            add_second_order(spectrum, second, second_plan, mu0[cases], mv0[cases])
        if first is not None:
            add_first_order(spectrum, first, first_plan, mu0[cases], mv0[cases])
        if chunk >= f.shape[0]:
            u, velocity, acceleration = spectrum.finish(system, n_out)
        else:
            into = np.moveaxis(states[cases], 0, 2)  # (2, n_out dofs, cases, n_out)
            done_u, done_v, done_a = spectrum.finish(system, n_out, into, acceleration[cases])
            if not np.may_share_memory(done_a, acceleration):
                acceleration[cases] = done_a
            if not np.may_share_memory(done_u, states):  # `finish` could not use `into`
                u[cases], velocity[cases] = done_u, done_v
        del spectrum
    if system.static_correction is not None:
        # the quasi-static response of the modes left out, at the requested dofs only
        static = _static_correction(system, f[..., :n_out], out, np.flatnonzero(carried))
        u += static
    else:
        static = None
    kept = None
    if keep:
        kept = _reduced_force(basis[1], f, carried, modal_samples, static, batched)
    if not batched:
        u, velocity, acceleration = u[0], velocity[0], acceleration[0]
    modes = system.modes
    info = {
        "N": t.size,
        "period": t.size * dt,
        "pad": pad,
        "interpolation": interpolation,
        "natural_frequencies": modes.omega,
        "damping_ratios": modes.zeta,
        "classical": modes.classical and not system.memory,
        "modes": system.truncation,
    }
    # `between` hands what the force's peaks between samples need to `specdyn.solve`
    # (`specdyn.response_peaks`), which replaces it by the response's continuation
    return Response(t[:n_out], u, velocity, acceleration, "sam", info, kept)


def _keeps_reduced_force(system: System, load, interpolation: str, out) -> bool:
    """Whether the response hands a `ReducedForce` over: a truncated model's rows under a
    reading the finer grid of its peaks takes (`specdyn.refined_peaks`), for samples."""
    return (
        system.truncated
        and not system.memory
        and interpolation in ("foh", "zoh")
        and not isinstance(load, PiecewiseLinear)
        and out.size < system.n_dof
    )


def _modal_samples(spectrum: Spectrum, shapes, f):
    """Phi^T f (m, cases, n_t) of a chunk: as its spectrum formed it, or (a chunk loaded
    on fewer dofs than modes) from those rows alone."""
    if spectrum.modal_samples is not None:
        return spectrum.modal_samples
    loaded = spectrum.loaded
    return np.moveaxis(np.matmul(shapes[loaded].T, f[:, loaded]), 0, 1)


def _reduced_force(mass_shapes, f, carried, modal_samples, static, batched) -> ReducedForce:
    """The `ReducedForce` of the force `f` (batch, n_dof, n_t): the modal forces and the
    static correction at the rows when more dofs carry a force than there are modes, else
    a copy of the loaded rows; never a view of `f`."""
    n_t = static.shape[-1] if static is not None else f.shape[-1]
    loaded = np.flatnonzero(carried)
    if loaded.size > mass_shapes.shape[1]:
        modal = np.concatenate(modal_samples, axis=1)[..., :n_t]  # (m, batch, n_t)
        basis = np.asarray(mass_shapes)
        coefficients = np.ascontiguousarray(np.moveaxis(modal, 0, 1))
    else:
        basis = np.zeros((f.shape[1], loaded.size))
        basis[loaded, np.arange(loaded.size)] = 1.0
        coefficients, static = f[:, loaded, :n_t], None  # a copy (fancy indexing)
    if not batched:
        coefficients = coefficients[0]
        static = None if static is None else static[0]
    for array in (basis, coefficients, static):
        if array is not None and array.flags.writeable:
            array.setflags(write=False)
    return ReducedForce(basis, coefficients, static)


def _solve_non_rational(system, t, dt, load, u0, v0, dofs, interpolation, fft_workers):
    """Non-rational memory terms: the surrogate by the SAM plus the remainder by the
    complex-frequency SAM (`specdyn.sam.window`)."""

    def solve_surrogate(base):
        try:
            return solve_sam(
                base, t, dt, load, u0, v0, interpolation=interpolation, fft_workers=fft_workers
            )
        except DefectiveFormError:  # a nearly defective surrogate: rational, so exactly
            if np.ndim(u0) != 1:  # by matrix exponentials (one case at a time)
                raise
            return solve_statespace(base, t, dt, load, u0, v0, interpolation=interpolation)

    u, v, a, info = solve_window(
        system,
        t,
        dt,
        load,
        u0,
        v0,
        dofs=dofs,
        interpolation=interpolation,
        workers=fft_workers,
        solve_surrogate=solve_surrogate,
    )
    if np.ndim(u0) == 1:
        u, v, a = u[0], v[0], a[0]
    modes = system.modes
    info |= {
        "N": t.size,
        "period": t.size * dt,
        "pad": 0,
        "interpolation": interpolation,
        "natural_frequencies": modes.omega,
        "damping_ratios": modes.zeta,
        "classical": False,
        "modes": system.truncation,
    }
    return Response(t, u, v, a, "sam", info)


def _times(matrix, x):
    """``matrix @ x``: a dense product on the calling thread (`specdyn._blas`), a sparse one
    as scipy makes it."""
    if isinstance(matrix, np.ndarray):
        return matmul_new(matrix, np.ascontiguousarray(x), float)
    return matrix @ x


def _static_correction(system: System, f, out, loaded=None):
    """``system.static_correction(f, out)``; for a force on a few dofs (`loaded`: those
    that carry a force, as the spectra found them), by the correction's columns at those
    dofs (built once per model and set of loaded dofs, in its plan store): one product, no
    solve with K per load."""
    if loaded is None:
        loaded = np.flatnonzero(np.any(f, axis=(0, 2)))
    if loaded.size == 0:
        return np.zeros((f.shape[0], out.size, f.shape[2]))
    if loaded.size > STATIC_CORRECTION_COLUMNS:
        return system.static_correction(f, out)

    def build():
        unit = np.zeros((system.n_dof, loaded.size))
        unit[loaded, np.arange(loaded.size)] = 1.0
        columns = system.static_correction(unit)  # (n_dof, loaded)
        columns.setflags(write=False)
        return columns

    columns = plans_of(system).get(("static correction", loaded.tobytes()), build)
    rows = np.moveaxis(f[:, loaded], 1, 0).reshape(loaded.size, -1)  # (loaded, batch n_t)
    term = matmul_new(columns[out], rows, float).reshape(out.size, f.shape[0], f.shape[2])
    return np.moveaxis(term, 1, 0)


def _exact_load(load, interpolation):
    if interpolation != "exact":
        return None
    if not isinstance(load, PiecewiseLinear):
        raise ValueError(
            "`interpolation` 'exact' needs a PiecewiseLinear force; for array samples use "
            "'foh' (straight lines between samples) or 'zoh' (held values)"
        )
    return load
