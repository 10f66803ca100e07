"""Frames in time: a `specdyn.frame.Frame` solved with nodal initial conditions whose
members' interiors are in the static shape of the nodal values, and the response inside a
member.

Method 'sam' (the default) is the exponential window on the frame's exact D(s), solved for
the load only (`specdyn.frame_window`), which also takes a base excitation (``ground``,
``direction``). Other methods solve the System of `Frame.system` (its memory terms refused
by those that take none); there u0 is the method's initial state and v0 enters by the exact
split ``u = v0 (t - t0) + [the response to u0 and the force f - K0 v0 (t - t0) - C0 v0]``
(K0 the static stiffness, C0 the dashpots and Kelvin-Voigt damping), a second solve of that
ramp, read exactly by the first-order hold.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from specdyn import _validation as check
from specdyn import frame_assembly, frame_dofs, frame_window
from specdyn._info import standard_info
from specdyn.lazy import is_dask_array
from specdyn.loads import PiecewiseLinear, as_load, default_reading
from specdyn.response import Response

#: A `specdyn.frame.Frame` (not imported: the frame imports this module).
Frame = Any


def member_response(frame: Frame, res: Response, member: int, x: ArrayLike) -> NDArray[np.float64]:
    """`Frame.member_response` (its docstring says what each argument is): the frame solved
    again with nodes at `x`."""
    problem = res.info.get("frame_problem") if isinstance(res, Response) else None
    if not isinstance(problem, _Problem) or problem.frame is not frame:
        raise ValueError("`res` must be a response of sd.solve(frame, ...) on this frame")
    if isinstance(member, bool) or not isinstance(member, (int, np.integer)):
        raise TypeError(f"`member` must be a member id (int); got {type(member).__name__}")
    if not 0 <= int(member) < len(frame._members):
        raise ValueError(
            f"`member` = {member} is not a member (the frame has {len(frame._members)})"
        )
    target = frame._members[int(member)]
    points = np.atleast_1d(check.as_finite_array(x, "x"))
    length = target.element.L
    if points.ndim != 1 or np.any(points <= 0) or np.any(points >= length):
        raise ValueError(f"`x` must be distances inside the member, 0 < x < {length:g}")
    order = np.argsort(points)
    split_frame, nodes = split_member(frame, int(member), points[order])
    n_old, layout = frame.n_dof, split_frame._layout()
    n_new = int((layout >= 0).sum())
    K = frame_window.static_and_damping(split_frame, frame_assembly.assembly(split_frame))[0]
    inner = slice(n_old, n_new)

    def interior(values):
        if values is None:
            return None
        values = check.as_finite_array(values, "u0")
        rest = -np.linalg.solve(K[inner, inner], K[inner, :n_old] @ values[..., None])
        return np.concatenate([values, rest[..., 0]], axis=-1)

    force = None if problem.force is None else _padded_force(problem.force, n_old, n_new, problem.t)
    rows = np.arange(n_old, n_new)
    u0, v0 = interior(problem.u0), interior(problem.v0)
    options = dict(problem.options)
    again = solve_once(
        split_frame, problem.solver, problem.t, force, u0, v0, problem.method, rows, options
    )
    if again.u.ndim != 2:
        raise ValueError("`res` is a batch: member_response takes one load case")
    out = np.zeros((points.size, 3) + again.u.shape[-1:])
    block = target.T[:3, :3]
    for k, node in enumerate(nodes):
        where = layout[node]
        carried = where >= 0
        values = np.zeros((3,) + again.u.shape[-1:])
        values[carried] = again.u[where[carried] - n_old]
        out[order[k]] = block @ values
    return out


def split_member(frame: Frame, member: int, points) -> tuple[Any, list[int]]:
    """A copy of the frame with `member` cut at the sorted distances `points` (new nodes
    after the existing ones), and the new nodes' ids."""
    new = type(frame)()
    new._nodes = list(frame._nodes)
    new._throw = list(frame._throw)
    new._lumped = {kind: dict(parts) for kind, parts in frame._lumped.items()}
    target = frame._members[member]
    x1, y1, _ = frame._nodes[target.nodes[0]]
    i, j = target.nodes
    cosine, sine = target.T[0, 0], target.T[0, 1]
    ids = []
    for distance in points:
        new._nodes.append((x1 + distance * cosine, y1 + distance * sine, frozenset()))
        ids.append(len(new._nodes) - 1)
    new._members = [m for k, m in enumerate(frame._members) if k != member]
    chain = [i, *ids, j]
    edges = np.concatenate([[0.0], points, [target.element.L]])
    for a, b, piece in zip(chain[:-1], chain[1:], np.diff(edges)):
        element = dataclasses.replace(target.element, L=float(piece))
        new._members.append(type(target)(element, (a, b), target.T))
    return new, ids


def solve(
    frame: Frame,
    solver: Callable[..., Response],
    t: ArrayLike,
    force: object,
    u0: ArrayLike | None = None,
    v0: ArrayLike | None = None,
    *,
    method: str = "sam",
    dofs=None,
    **options,
) -> Response:
    """`Frame.solve_with` (its docstring says what each argument is): the frame solved by
    the exponential window on its D(s) (`specdyn.frame_window`), or by `solver` on its
    System where the window does not apply, the members' interiors in the static shape of
    u0 and v0."""
    frame_dofs.require_no_mechanism(frame)
    response = solve_once(frame, solver, t, force, u0, v0, method, dofs, dict(options))
    # what `member_response` needs to solve the frame again with nodes inside a member
    problem = _Problem(frame, solver, response.t, force, u0, v0, method, dict(options))
    return response.with_info({"frame_problem": problem})


#: The options of a frame's SAM (the window); `ground` and `direction` its base excitation.
WINDOW_OPTIONS = ("interpolation", "fft_workers", "ground", "direction")


def solve_once(frame: Frame, solver, t, force, u0, v0, method, dofs, options) -> Response:
    times, dt = check.time_grid(t)
    ground = _ground(frame, options.pop("ground", None), options.pop("direction", None), times)
    if method != "sam":
        if ground is not None:
            raise ValueError("`ground`: base excitation of a frame is solved by method 'sam'")
        return _on_system(frame, solver, times, force, u0, v0, method, dofs, options)
    check.check_options("sam (a frame)", options, WINDOW_OPTIONS)
    reading = options.get("interpolation")
    if reading is not None:
        check.check_choice(reading, "interpolation", ("foh", "zoh", "exact", "trig"))
    if reading == "trig":
        raise ValueError(
            "`interpolation` 'trig' is not available for a frame: the trigonometric "
            "interpolant never ends, so its transient has no exact form; use 'foh', 'zoh' "
            "or 'exact'"
        )
    n = frame.n_dof
    if force is None:
        if ground is None:
            raise ValueError("`force` is None: give nodal forces, or `ground` for a frame")
        samples = None
        batch = None
    else:
        if is_dask_array(force):
            raise ValueError("`force`: a dask batch of a frame is not supported; solve per case")
        load = as_load(force, n, times)
        reading = default_reading(load) if reading is None else reading
        samples, reading = _samples(load, times, reading)
        batch = samples.shape[0] if samples.ndim == 3 else None
        if samples.ndim == 2:
            samples = samples[None]
    reading = reading or "foh"
    if ground is not None and batch is not None:
        raise ValueError("`ground` takes one load case: `force` is a batch")
    initial_u = check.initial_vector(u0, "u0", n, batch)
    initial_v = check.initial_vector(v0, "v0", n, batch)
    rows = check.output_dofs(dofs, n)
    rows = np.arange(n) if rows is None else rows
    result = frame_window.respond(
        frame,
        times,
        samples,
        np.atleast_2d(initial_u),
        np.atleast_2d(initial_v),
        rows,
        reading,
        ground=ground,
        workers=options.get("fft_workers"),
    )
    u, v, a = result.u, result.v, result.a
    if batch is None:
        u, v, a = u[0], v[0], a[0]
    estimates = dict(zip("uva", result.estimates.tolist()))
    info: dict[str, Any] = {
        "method": "sam",
        "interpolation": reading,
        "n_t": times.size,
        "dt": dt,
        "dofs": rows,
        "batch": batch,
        "N": result.n_pad,
        "period": result.n_pad * dt,
        "path": "frame",
        "bands": result.pairs,
        "error_estimate": estimates["u"],
        "error_estimates": estimates,
    }
    if ground is not None:
        d, vg, ag = frame_window.ground_motion(ground.record, times, reading)
        e_free = frame_window.ground_patterns(frame, ground.direction)[3]
        info["influence"] = e_free[rows, None]
        info["support_motion"] = {"u": d[None], "v": vg[None], "a": ag[None]}
    if estimates["u"] > frame_window.WARN_RTOL * max(np.abs(u).max(initial=0.0), 1e-300):
        warnings.warn(
            f"the frame's response has an estimated error of {estimates['u']:.2e} "
            f"({result.pairs} pairs of alias bands summed): a shorter time step helps",
            RuntimeWarning,
            stacklevel=4,
        )
    response = Response(times, u, v, a, "sam", standard_info(info))
    return response.with_between("a frame: its response at the samples only")


def _samples(load, times, reading):
    """The samples (n, n_t) or (batch, n, n_t) of `load` and their reading, 'foh' or 'zoh'
    (an exact piecewise-linear load continuous with its knots on the samples is its foh);
    ValueError for another exact load."""
    check.check_choice(reading, "interpolation", ("foh", "zoh", "exact"))
    if reading != "exact":
        return np.asarray(load.at(times), dtype=float), reading
    if not isinstance(load, PiecewiseLinear):
        raise ValueError(
            "`interpolation` 'exact' needs a PiecewiseLinear force; for array samples use "
            "'foh' (straight lines between samples) or 'zoh' (held values)"
        )
    knots = load.breakpoints
    steps = (knots - times[0]) / (times[1] - times[0])
    inside = knots[(knots > times[0]) & (knots <= times[-1])]
    on_grid = np.all(np.abs(steps - np.rint(steps)) <= 1e-9) or inside.size == 0
    continuous = np.array_equal(load.at(inside), load.left(inside)) if inside.size else True
    if not (on_grid and continuous):
        raise ValueError(
            "`force`: a frame takes a PiecewiseLinear force whose knots are on the samples "
            "and that is continuous (its 'foh'); resample it at `t`"
        )
    return np.asarray(load.at(times), dtype=float), "foh"


def _ground(frame: Frame, record, direction, times) -> frame_window.Ground | None:
    """The base excitation asked for (`ground`, `direction`), checked."""
    if record is None:
        if direction is not None:
            raise ValueError("`direction` is given without `ground`")
        return None
    values = check.as_finite_array(record, "ground", copy=True)
    if values.shape != times.shape:
        raise ValueError(f"`ground` has shape {values.shape}; expected {times.shape} from `t`")
    if direction is None:
        direction = "ux"
    if isinstance(direction, str):
        names = {"ux": (1.0, 0.0), "uy": (0.0, 1.0)}
        if direction not in names:
            raise ValueError(
                f"`direction` must be 'ux', 'uy' or a vector (x, y); got {direction!r}"
            )
        vector = np.array(names[direction])
    else:
        vector = check.as_finite_array(direction, "direction", copy=True)
        if vector.shape != (2,):
            raise ValueError(f"`direction` has shape {vector.shape}; expected (2,): (x, y)")
        if not vector.any():
            raise ValueError("`direction` is (0, 0): the ground would not move")
    frame_window.ground_patterns(frame, vector)  # refuses throw-off members
    return frame_window.Ground(values, vector)


def _on_system(frame: Frame, solver, times, force, u0, v0, method, dofs, options) -> Response:
    """The frame solved by `solver` (any method) on its System: u0 as the method's initial
    state, v0 by the exact split ``u = v0 (t - t0) + [the response to u0 and the force
    f - K0 v0 (t - t0) - C0 v0]`` (a second solve, the ramp read exactly by 'foh')."""
    model = frame.system()
    main = solver(model, times, force, u0, None, method=method, dofs=dofs, **options)
    if v0 is None:
        return main
    velocity = check.as_finite_array(v0, "v0")
    if velocity.shape[-1:] != (model.n_dof,) or velocity.ndim > 2:
        raise ValueError(
            f"`v0` has shape {velocity.shape}; expected ({model.n_dof},) (or (batch, "
            f"{model.n_dof}) for a batch)"
        )
    if not velocity.any():
        return main
    elapsed = times - times[0]
    K0, C0 = frame_window.static_and_damping(frame, frame_assembly.assembly(frame))
    ramp = -np.einsum("ij,...j->...i", K0, velocity)[..., None] * elapsed
    ramp = ramp - np.einsum("ij,...j->...i", C0, velocity)[..., None]
    extra = dict(options)
    if "interpolation" in extra:
        extra["interpolation"] = "foh"  # a straight line: exact in the first-order hold
    second = solver(model, times, ramp, None, None, method=method, dofs=dofs, **extra)
    rows = main.info["dofs"]
    shift = velocity[..., rows]
    u = main.u + second.u + shift[..., None] * elapsed
    v = main.v + second.v + shift[..., None]
    info = dict(main.info)
    for key in ("error_estimate",):
        if info.get(key) is not None and second.info.get(key) is not None:
            info[key] = info[key] + second.info[key]
    if info.get("error_estimates") is not None and second.info.get("error_estimates"):
        info["error_estimates"] = {
            name: info["error_estimates"][name] + second.info["error_estimates"][name]
            for name in info["error_estimates"]
        }
    return Response(times, u, v, main.a + second.a, main.method, info)


@dataclass(frozen=True)
class _Problem:
    """A frame's time problem as it was solved (for `Frame.member_response`)."""

    frame: Frame
    solver: Callable[..., Response]
    t: NDArray[np.float64]
    force: object
    u0: Any
    v0: Any
    method: str
    options: dict

    def __repr__(self) -> str:
        return f"<the frame's problem: {self.t.size} samples, method {self.method!r}>"


def _padded_force(force, n_old: int, n_new: int, t):
    """`force` on the dofs of a frame with n_new - n_old dofs added (zero there)."""
    extra = n_new - n_old
    if isinstance(force, PiecewiseLinear):
        values = np.concatenate([force.values, np.zeros((extra, force.values.shape[1]))])
        return PiecewiseLinear(force.times, values)
    if callable(force):

        def padded(times):
            values = np.atleast_2d(np.asarray(force(times), dtype=float))
            return np.concatenate([values, np.zeros((extra, values.shape[-1]))])

        return padded
    samples = np.asarray(force, dtype=float)
    if samples.ndim == 1:
        samples = samples[None]
    shape = samples.shape[:-2] + (extra, samples.shape[-1])
    return np.concatenate([samples, np.zeros(shape)], axis=-2)
