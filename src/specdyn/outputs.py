"""What engineers read from a response: absolute accelerations, base shear, drifts, peaks.

For a ground motion the equations are solved relative to the ground,
``M u'' + C u' + K u = -M r a_g(t)`` (r the influence vector: ones for a horizontal motion of
a shear building). The absolute acceleration is ``u'' + r a_g``, the base shear the sum of
the restoring forces ``r^T (K u + C v)`` (equal to ``-r^T M (u'' + r a_g)``), and the storey
drifts of a chain ``u_i - u_{i-1}`` (``u_1`` against the ground).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from specdyn import _validation as check
from specdyn.response import Response
from specdyn.response_peaks import SAMPLED_METHODS
from specdyn.system import System


def ground_motion_outputs(
    system: System, response: Response, ag: ArrayLike, direction: ArrayLike | None = None
) -> dict[str, NDArray[np.float64]]:
    """Absolute accelerations, base shear and storey drifts of a ground-motion response.

    Parameters
    ----------
    system : System
        The system that was solved.
    response : Response
        The response relative to the ground, all dofs (``u``, ``v``, ``a`` (n_dof, n_t)).
    ag : array_like (n_t,)
        The ground acceleration at ``response.t``.
    direction : array_like (n_dof,), optional
        The influence vector r (ones by default).

    Returns
    -------
    dict
        ``"a_abs"`` (n_dof, n_t), ``"base_shear"`` (n_t,), ``"drift"`` (n_dof, n_t).

    Raises
    ------
    ValueError
        If the response is a batch or a subset of dofs, or `ag`, `direction` have the wrong
        shape.

    Examples
    --------
    >>> import numpy as np, specdyn as sd
    >>> building = sd.System.shear_building([1.0e3, 1.0e3], [1.0e6, 1.0e6], damping=0.05)
    >>> t = np.linspace(0.0, 2.0, 201)
    >>> ag = np.sin(2 * np.pi * t)                             # m/s^2
    >>> res = sd.solve(building, t, -building.M @ np.ones((2, 1)) * ag)
    >>> out = ground_motion_outputs(building, res, ag)
    >>> sorted(out), out["a_abs"].shape, out["base_shear"].shape
    (['a_abs', 'base_shear', 'drift'], (2, 201), (201,))

    The base shear balances the floors' inertia forces, ``V = -sum_j m_j a_abs,j``:

    >>> bool(np.allclose(out["base_shear"], -1.0e3 * out["a_abs"].sum(axis=0)))
    True
    """
    if response.u.ndim != 2 or response.u.shape[0] != system.n_dof:
        raise ValueError(
            "`response` must be one case with every dof (solve without `dofs=`, one load case)"
        )
    record = check.as_finite_array(ag, "ag")
    if record.shape != response.t.shape:
        raise ValueError(f"`ag` has shape {record.shape}; expected {response.t.shape}")
    r = check.influence_vector(direction, system.n_dof)
    u, v, a = response.u, response.v, response.a
    a_abs = a + r[:, None] * record[None, :]
    if system.memory:
        # the memory terms' forces too: from equilibrium, r^T (K u + C v + p) = -r^T M a_abs
        base_shear = -(r @ (system.M @ a_abs))
    else:
        base_shear = r @ (system.K @ u + system.C @ v)
    drift = np.diff(u, axis=0, prepend=0.0)
    return {"a_abs": a_abs, "base_shear": np.asarray(base_shear), "drift": drift}


def peak_table(
    t: ArrayLike, quantities: dict[str, ArrayLike]
) -> list[tuple[str, int, float, float]]:
    """Rows ``(quantity, dof, peak, time)``: the largest absolute value of each row of each quantity
    and the first time it is reached; dof is 1-based, 0 for a quantity of one row (base
    shear).

    Parameters
    ----------
    t : array_like (n_t,)
        The times.
    quantities : dict of str to array_like (rows, n_t) or (n_t,)
        Named histories.

    Returns
    -------
    list of tuple

    Examples
    --------
    >>> import numpy as np
    >>> peak_table(np.array([0.0, 0.1, 0.2]), {"u": np.array([[0.0, -2.0, 1.0]])})
    [('u', 1, 2.0, 0.1)]
    """
    times = np.asarray(t, dtype=float)
    rows = []
    for name, values in quantities.items():
        data = np.asarray(values, dtype=float)
        single = data.ndim == 1
        for index, row in enumerate(np.atleast_2d(data)):
            k = int(np.argmax(np.abs(row)))
            rows.append((name, 0 if single else index + 1, float(abs(row[k])), float(times[k])))
    return rows


def continuous_peak_rows(
    system: System,
    response: Response,
    dofs,
    *,
    ground=None,
    drifts: bool = False,
    storey_heights=None,
    samples_only: bool = False,
) -> list[tuple[str, int, float, float]]:
    """Rows ``(quantity, dof, peak, time)`` of the peaks table of `specdyn solve`: the peaks
    of the continuous response (exact between samples, `Response.peaks`), or of the
    samples only.

    Parameters
    ----------
    system : System
        The system solved.
    response : Response
        One case, every dof (with `ground`, `drifts` or `storey_heights`), or `dofs`.
    dofs : sequence of int
        0-based dofs of the rows of u, v, a (and a_abs).
    ground : tuple (ag, direction), optional
        A ground motion: rows a_abs and base_shear (``r^T (K u + C v)``).
    drifts : bool
        Rows drift (``u_i - u_{i-1}``).
    storey_heights : array_like (n,), optional
        Rows drift, drift_ratio, shear and overturning (`specdyn.storey_response`).
    samples_only : bool
        The largest samples instead.

    Returns
    -------
    list of tuple
        dof 1-based; 0 for the base shear.

    Raises
    ------
    ValueError
        If the response cannot be continued between samples (unless `samples_only`).
    """
    from specdyn.refined_peaks import RefinedBetween, polynomial_peaks, read_on
    from specdyn.response_peaks import BetweenSamples, continuous_peaks, output_matrices
    from specdyn.storeys import storey_matrices

    n = system.n_dof
    index = list(dofs) if response.u.shape[0] == n else list(range(len(dofs)))
    outputs = _output_histories(system, response, dofs, ground, drifts, storey_heights)
    r = np.ones(n) if ground is None else check.influence_vector(ground[1], n)
    samples = np.vstack([values for _, values, _, _, _ in outputs])
    size = np.abs(samples)
    between = response.between
    exact = not samples_only and not (between is None and response.method in SAMPLED_METHODS)
    if exact and isinstance(between, RefinedBetween):
        # no finite state: the same rows from the response on a finer grid (same reading)
        fine = between.fine_response()
        fine_ground = None
        if ground is not None:
            ag = np.asarray(ground[0])[None]
            fine_ground = (read_on(fine.t, response.t, ag, between.interpolation)[0], ground[1])
        fine_outputs = _output_histories(system, fine, dofs, fine_ground, drifts, storey_heights)
        fine_samples = np.vstack([values for _, values, _, _, _ in fine_outputs])
        peaks, times, _ = polynomial_peaks(fine.t, fine_samples, between.per_step)
        below = size.max(axis=1) > peaks
        peaks = np.where(below, size.max(axis=1), peaks)
        times = np.where(below, response.t[size.argmax(axis=1)], times)
    elif exact:
        if not isinstance(between, BetweenSamples):
            response.peaks("u")  # raises, saying why
        matrices = []
        for _, _, _, kind, heights in outputs:
            if kind in ("u", "v", "a", "a_abs"):
                E, D = output_matrices(system, kind)
                E, D = E[index], D[index]
            elif kind == "base_shear":
                M, C, K = system.dense("the base shear")
                E, D = (r @ np.hstack([K, C]))[np.newaxis], np.zeros((1, n))
                if system.memory:  # as its history: -r^T M a_abs (the memory forces too)
                    E = -(r @ M) @ output_matrices(system, "a_abs")[0][np.newaxis]
            else:
                E, D = storey_matrices(system, heights)[kind], np.zeros((n, n))
            matrices.append((E, D))
        E = np.vstack([m[0] for m in matrices])
        D = np.vstack([m[1] for m in matrices])
        # one search for every output: the reading of the load is made once
        peaks, times = continuous_peaks(
            between, np.asarray(response.u), np.asarray(response.v), E, D
        )
    else:
        peaks, times = size.max(axis=1), response.t[size.argmax(axis=1)]
    rows: list[tuple[str, int, float, float]] = []
    start = 0
    for name, values, labels, _, _ in outputs:
        stop = start + values.shape[0]
        rows += [
            (name, d, float(p), float(w))
            for d, p, w in zip(labels, peaks[start:stop], times[start:stop])
        ]
        start = stop
    return rows


def model_peak_rows(
    model: Any, response: Response, *, samples_only: bool = False
) -> list[tuple[str, int, float, float]]:
    """Rows ``(quantity, dof, peak, time)`` of a model file's ``[output] summary`` (the
    peaks.csv of `specdyn solve`): u, v, a at the model's output dofs; for a ground motion
    a_abs and the base shear; storey drifts with ``[output] drifts = true``; drift ratios,
    storey shears and overturning moments with ``[system] storey_heights``.

    Parameters
    ----------
    model : specdyn.io.Model
        A model file read by `specdyn.io.read_model`: its system, dofs, ground, drifts,
        storey_heights and path are used.
    response : Response
        The model's response: of every dof when the model has a ground motion, drifts or
        storey heights; else of every dof or of the model's dofs.
    samples_only : bool
        Peaks of the samples instead of the continuous response's (exact between samples).

    Returns
    -------
    list of tuple
        As `continuous_peak_rows` gives them: dof 1-based, 0 for the base shear.

    Raises
    ------
    specdyn._errors.InputError
        If the model asks for ground, drift or storey rows and `response` is not of every
        dof (the message names the model file).
    ValueError
        If the response cannot be continued between samples (unless `samples_only`).

    Examples
    --------
    >>> import numpy as np
    >>> from types import SimpleNamespace
    >>> import specdyn as sd
    >>> system = sd.System([[1.0]], [[0.0]], [[4.0]])
    >>> t = np.linspace(0.0, 1.0, 101)
    >>> response = sd.solve(system, t, np.zeros((1, t.size)), [0.5], [0.0])
    >>> model = SimpleNamespace(system=system, dofs=None, ground=None, drifts=False,
    ...                         storey_heights=None, path="m.toml")
    >>> [(q, d, round(p, 6)) for q, d, p, _ in model_peak_rows(model, response)]
    [('u', 1, 0.5), ('v', 1, 1.0), ('a', 1, 2.0)]
    """
    from specdyn._errors import InputError

    n = model.system.n_dof
    dofs = model.dofs if model.dofs is not None else list(range(n))
    needs_all = model.ground is not None or model.drifts or model.storey_heights is not None
    if needs_all and response.u.shape[0] != n:
        raise InputError(f"{model.path}: [output] summary needs the response of every dof")
    return continuous_peak_rows(
        model.system,
        response,
        dofs,
        ground=model.ground,
        drifts=model.drifts,
        storey_heights=model.storey_heights,
        samples_only=samples_only,
    )


def _output_histories(system, response, dofs, ground, drifts, storey_heights) -> list:
    """The rows of the peaks table as (name, samples (rows, n_t), dof labels, kind, storey
    heights or None), from `response`'s samples."""
    from specdyn.storeys import storey_response

    n = system.n_dof
    full = response.u.shape[0] == n
    index = list(dofs) if full else list(range(len(dofs)))
    numbers = [d + 1 for d in dofs]
    every = list(range(1, n + 1))
    # (name, samples (rows, n_t), 1-based dof numbers or [0], E of y = E [u; v] + D f, D)
    outputs: list[tuple[str, Any, list[int], str, Any]] = []
    for name in ("u", "v", "a"):
        outputs.append((name, response.history(name)[index], numbers, name, None))
    if ground is not None:
        ag, direction = ground
        grounded = response.with_ground(ag, direction)
        outputs.append(("a_abs", grounded.history("a_abs")[index], numbers, "a_abs", None))
        shear = ground_motion_outputs(system, response, ag, direction)["base_shear"]
        outputs.append(("base_shear", shear[np.newaxis], [0], "base_shear", None))
    if storey_heights is not None:
        if ground is None:
            raise ValueError("storey quantities need a ground motion ([load] ground)")
        storeys = storey_response(response, storey_heights, *ground, system=system)
        for name in ("drift", "drift_ratio", "shear", "overturning"):
            outputs.append((name, storeys.history(name), every, name, storeys.heights))
    elif drifts:
        drift = np.diff(np.asarray(response.u), axis=0, prepend=0.0)
        outputs.append(("drift", drift, every, "drift", np.ones(n)))
    return outputs


def storey_columns(system: System, response: Response, storey_heights, ground) -> dict:
    """The storey histories for the response file (`specdyn.storey_response`).

    Parameters
    ----------
    system : System
        The system solved.
    response : Response
        One case, every dof, relative to the ground.
    storey_heights : array_like (n,)
        Storey heights, bottom to top.
    ground : tuple (ag, direction)
        The ground motion.

    Returns
    -------
    dict
        ``"drift"``, ``"drift_ratio"``, ``"shear"``, ``"overturning"``: (n, n_t) each.
    """
    from specdyn.storeys import storey_response

    storeys = storey_response(response, storey_heights, *ground, system=system)
    return {
        name: storeys.history(name) for name in ("drift", "drift_ratio", "shear", "overturning")
    }


SUPPORT_QUANTITIES = ("u", "v", "a", "u_total", "v_total", "a_total")


def support_peak_rows(
    response: Response, *, samples_only: bool = False
) -> list[tuple[str, int, float, float]]:
    """Rows ``(quantity, dof, peak, time)`` of a multi-support response: the free dofs'
    dynamic part u, v, a and total motion u_total, v_total, a_total (dof: 1-based number
    in the full model).

    Parameters
    ----------
    response : Response
        From ``solve(..., supports=...)``.
    samples_only : bool
        The largest samples instead of the continuous response's peaks.

    Returns
    -------
    list of tuple
    """
    numbers = [int(d) + 1 for d in response.info["free_dofs"]]
    rows = []
    for name in SUPPORT_QUANTITIES:
        peaks = response.peaks(name, samples_only=samples_only)
        times = response.peak_times(name, samples_only=samples_only)
        rows += [(name, d, float(p), float(w)) for d, p, w in zip(numbers, peaks, times)]
    return rows


def write_support_response(path, response: Response) -> None:
    """A multi-support response as CSV (t, then u, v, a, u_total, v_total, a_total of each
    free dof, numbered as in the full model) or NPZ (those arrays, and ``dofs``).

    Parameters
    ----------
    path : pathlib.Path
        The file (.csv or .npz).
    response : Response
        From ``solve(..., supports=...)``.
    """
    numbers = [int(d) + 1 for d in response.info["free_dofs"]]
    arrays = {name: response.history(name) for name in SUPPORT_QUANTITIES}
    if str(path).lower().endswith(".npz"):
        with open(path, "wb") as handle:
            stored: dict[str, Any] = {"t": response.t, "dofs": np.array(numbers), **arrays}
            np.savez(handle, **stored)
        return
    header = ["t"] + [f"{name}{d}" for name in SUPPORT_QUANTITIES for d in numbers]
    data = np.column_stack(
        [response.t] + [row for name in SUPPORT_QUANTITIES for row in arrays[name]]
    )
    np.savetxt(path, data, delimiter=",", header=",".join(header), comments="", fmt="%.17g")
