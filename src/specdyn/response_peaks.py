"""Exact peaks of a response between its samples.

A response of an exact method is the exact solution of ``x' = A x + B f(t)`` (first-order
form, ``x = [u; v]``) for one reading of the force between samples. Inside the step
``[t_j, t_j + dt]`` it is therefore known from the state at ``t_j`` alone:

- the holds (``"foh"``, ``"zoh"``, ``"exact"``: the force is linear between breakpoints, a
  `PiecewiseLinear`): ``x(t_j + s) = Phi(s) x_j + Gamma0(s) f_j + Gamma1(s) g s`` from the
  grid point (sample or breakpoint) just before, with f_j and the slope g of the force there
  (`specdyn._exact.foh_coefficients`);
- ``"trig"`` (the samples' trigonometric interpolant, period T = N dt):
  ``x(t_j + s) = x_p(t_j + s) + Phi(s) (x_j - x_p(t_j)) + Psi(s) xi(t_j)``, with x_p the
  steady state of the interpolant's bins, ``X_k = (i w_k - A)^-1 B W_k``, and the bins where
  that would divide by (nearly) zero (the mean, and bins next to an eigenvalue of A)
  integrated exactly by augmenting the state with their sinusoids xi (``xi' = Omega xi``).

The state is ``[u; v]`` of a viscous system, ``[u; v; y]`` with rational memory terms (the
internal variables y recovered at the samples), the kept modes' ``[q; q']`` of a truncated
model, or that of a multi-support excitation (`specdyn.peak_forms`).

Every output searched is linear, ``y = E x + D f`` (u, v, a, absolute acceleration, drifts,
storey shears, overturning moments). Each step is cut into K pieces with ``|lambda|_max dt
/ K <= MAX_PHASE_STEP`` (lambda the eigenvalues of A), y is evaluated exactly at the pieces'
ends, and around each local maximum of ``|y|`` there within `MARGIN` of the largest, ``|y|`` is
maximised over the two pieces beside it by golden-section search on the exact y(s); the
peak's value is stationary there, so its error is quadratic in the search's.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from specdyn import peak_forms
from specdyn._validation import as_finite_array, check_choice, influence_vector
from specdyn.between_readings import NEAR_BIN as NEAR_BIN  # re-exported
from specdyn.between_readings import propagate as propagate  # re-exported
from specdyn.between_readings import reading_of
from specdyn.loads import PiecewiseLinear
from specdyn.peak_forms import output_matrices, support_matrices, unavailable

#: Pieces of a step have |lambda|_max h at most this (two pieces: less than pi / 2, so that
#: ``|y|`` of a mode has at most one maximum in the two pieces beside a node).
MAX_PHASE_STEP = 0.5
#: Nodes within this fraction of the largest ``|y|`` at the nodes are searched around (a piece
#: of phase MAX_PHASE_STEP holds at most 1 / cos(1/4) - 1 = 3 % more than its ends).
MARGIN = 0.1
#: Golden-section steps: the bracket shrinks to 0.618^GOLDEN_STEPS (4e-9) of two pieces.
GOLDEN_STEPS = 40
#: After this many golden-section steps, candidates more than PRUNE_MARGIN below the best
#: of their row are dropped.
PRUNE_AFTER = 16
PRUNE_MARGIN = 1e-3
#: Methods whose answer is exact between samples for their reading of the force.
EXACT_METHODS = ("sam", "modal", "statespace")
#: Methods that define the response at the samples only (their peaks are the samples').
SAMPLED_METHODS = ("rk4", "rk45", "newmark")


@dataclass(frozen=True)
class BetweenSamples:
    """What a response needs to be continued between its samples: the system, the load
    and its reading, as `specdyn.solve` saw them (no arrays of the caller's).

    Attributes
    ----------
    system : System
        The system solved (full, viscous or without memory terms).
    t : ndarray (n_t,)
        The output times.
    load : PiecewiseLinear, or ndarray (n_dof, n_t) or (batch, n_dof, n_t)
        The force as given: a `PiecewiseLinear`, or samples at `t` (a private copy).
    interpolation : str
        ``"trig"``, ``"foh"``, ``"zoh"`` or ``"exact"``.
    pad, jump_average : int, bool
        The SAM's options of the trigonometric reading.
    matrices : tuple (A, B) or None
        A first-order form other than the system's: that of a multi-support excitation
        (`specdyn.supports`), ``z = [u_f; v_f; d_s; v_s]`` driven by the support
        accelerations (the `load`).
    influence : ndarray (n_free, n_support) or None
        Its static influence matrix R (the response holds ``u_f - R d_s``).
    support : tuple (d_s, v_s) or None
        Its support displacements and velocities at `t`.
    impulses : tuple of str
        The quantities that hold impulses at the samples (a multi-support excitation by
        displacements read as straight lines: ``"a"``, and ``"a_total"`` when the support
        dofs have mass coupling to the free ones); they have no peak.
    """

    system: Any
    t: NDArray[np.float64]
    load: Any
    interpolation: str
    pad: int = 0
    jump_average: bool = False
    matrices: Any = None
    influence: Any = None
    support: Any = None
    impulses: tuple[str, ...] = ()

    def first_order(self):
        """(A, B) of the first-order form that the state obeys (`specdyn.peak_forms`)."""
        if self.matrices is not None:
            return self.matrices
        if self.system.truncated:
            return peak_forms.truncated_form(self.system)
        return self.system.state_matrices

    def state(self, u, v) -> NDArray[np.float64]:
        """The first-order state at the samples from the response's u, v (with memory
        terms [u; v] only: the readings complete it with the internal variables)."""
        if self.influence is None:
            if self.system.truncated:
                return peak_forms.truncated_state(self.system, u, v)
            return np.concatenate([u, v])
        d_s, v_s = self.support
        R = self.influence
        return np.concatenate([u + R @ d_s, v + R @ v_s, d_s, v_s])

    def case(self, index: int) -> BetweenSamples:
        """One load case of a batch."""
        if isinstance(self.load, RecoveredForce) and self.load.u.ndim == 3:
            return replace(self, load=self.load.case(index))
        if isinstance(self.load, np.ndarray) and self.load.ndim == 3:
            return replace(self, load=self.load[index])
        return self

    def held(self):
        """The load as given: a `PiecewiseLinear`, or its samples at `t` (an array)."""
        if isinstance(self.load, RecoveredForce):
            return self.load.samples()
        return self.load

    def samples(self) -> NDArray[np.float64]:
        """The force at the samples as the reading uses it (n_dof, n_t)."""
        if isinstance(self.load, PiecewiseLinear):
            f = self.load.at(self.t)
            if self.interpolation == "trig" and self.jump_average:
                f = 0.5 * (f + self.load.left(self.t))
            return f
        return self.held()


@dataclass(frozen=True)
class RecoveredForce:
    """The force at the samples of a viscous system's response, recovered from it when
    asked for: ``f = M a + C v + K u`` (the equation of motion at the samples, from which
    every exact method's ``a`` comes), so that no copy of the caller's force is kept.

    Attributes
    ----------
    system : System
        Viscous, with its full matrices.
    u, v, a : ndarray (n_dof, n_t) or (batch, n_dof, n_t)
        The response's own read-only arrays.
    """

    system: Any
    u: NDArray[np.float64]
    v: NDArray[np.float64]
    a: NDArray[np.float64]

    def samples(self) -> NDArray[np.float64]:
        """``M a + C v + K u`` at the samples."""
        M, C, K = self.system.dense("the force at the samples")
        return np.matmul(M, self.a) + np.matmul(C, self.v) + np.matmul(K, self.u)

    def case(self, index: int) -> RecoveredForce:
        """One load case of a batch."""
        return RecoveredForce(self.system, self.u[index], self.v[index], self.a[index])


QUANTITIES = ("u", "v", "a", "a_abs", "u_total", "v_total", "a_total")


def attach(
    response,
    system,
    load,
    method: str,
    options: dict,
    all_dofs: bool,
    force=None,
    initial=None,
    solve=None,
):
    """`response` continued between samples: its `BetweenSamples` (or why it cannot be);
    see `between_samples`."""
    between = between_samples(
        response, response.info, system, load, method, options, all_dofs, force, initial, solve
    )
    return response if between is response.between else response.with_between(between)


def between_samples(
    response,
    info,
    system,
    load,
    method: str,
    options: dict,
    all_dofs: bool,
    force=None,
    initial=None,
    solve=None,
):
    """What continues `response` between its samples (a `BetweenSamples`, a
    `RefinedBetween`, or a sentence saying why it cannot be), its `info` (the reading, the
    rows) given apart (the response may not carry it yet).

    The load is kept as cheaply as its result allows, never as the caller's memory: a
    `PiecewiseLinear` as is (private, read-only); samples converted from the caller's
    `force` (a list, another dtype) as that private array; the caller's own array, for a
    viscous system with its full matrices, not at all (`RecoveredForce`: from the
    response's u, v, a when the peaks are asked for); otherwise a read-only copy. A system
    without a finite state (non-rational memory terms) keeps the problem, its `initial`
    conditions (u0, v0) and `solve`, to solve it again on a finer grid
    (`specdyn.refined_peaks`); so do some rows of a model, those of a truncated model's
    SAM response with the `ReducedForce` the solver hands over as the response's `between`
    (the modal forces and the static correction at the rows it formed) for the force.
    """
    if method in SAMPLED_METHODS:
        return response.between
    refinable = (
        method in EXACT_METHODS
        and solve is not None
        and initial is not None
        and info.get("interpolation") in ("foh", "zoh", "exact")
    )
    if refinable and ((system.memory and not system.rational) or not all_dofs):
        # no finite state, or not every dof's: solved again on a finer grid when asked
        rows = None if all_dofs else np.array(info["dofs"])
        interpolation = info["interpolation"]
        return _refined(
            response, system, load, method, options, initial, solve, rows, interpolation, force
        )
    reason = unavailable(system, method, all_dofs)
    if reason is not None:
        return reason
    interpolation = (
        info.get("interpolation")
        or options.get("interpolation")
        or ("exact" if isinstance(load, PiecewiseLinear) else "foh")
    )
    kept: Any = load  # a PiecewiseLinear: its arrays are private and read-only
    if not isinstance(load, PiecewiseLinear):
        samples = getattr(load, "samples", None)
        if not _callers(samples, force):
            kept = samples  # converted from the caller's argument: private already
            kept.setflags(write=False)
        elif samples is not None and not system.memory and not system.truncated:
            kept = RecoveredForce(system, response.u, response.v, response.a)
        else:
            kept = np.array(samples if samples is not None else load.at(response.t))
            kept.setflags(write=False)
    between = BetweenSamples(
        system,
        response.t,
        kept,
        interpolation,
        options.get("pad", 0),
        bool(options.get("jump_average", False)),
    )
    return between


def _callers(samples, force) -> bool:
    """Whether the load's `samples` may be the caller's memory (None: no samples): a new
    array of its own, not a view of `force`, is private (converted from the caller's list
    or dtype) and can be kept as it is, read-only."""
    return (
        samples is None
        or not samples.flags.owndata
        or (isinstance(force, np.ndarray) and np.may_share_memory(samples, force))
    )


def _refined(response, system, load, method, options, initial, solve, rows, interpolation, force):
    """The `RefinedBetween` of a response without a finite state (private copies, or the
    load's own private samples), or of some rows only: of a truncated model's SAM
    response, the `ReducedForce` the solver hands over as its `between` (the modal forces
    and the static correction at the rows it formed) instead of a copy of the force."""
    from specdyn.refined_peaks import ReducedForce, RefinedBetween

    kept: Any = load
    if isinstance(response.between, ReducedForce) and not isinstance(load, PiecewiseLinear):
        kept = response.between  # what the SAM formed of the force anyway: no copy of it
    elif not isinstance(load, PiecewiseLinear):
        samples = getattr(load, "samples", None)
        if _callers(samples, force):
            kept = np.array(samples if samples is not None else load.at(response.t))
        else:
            kept = samples
        kept.setflags(write=False)
    u0, v0 = (np.array(x, dtype=float) for x in initial)
    for x in (u0, v0):
        x.setflags(write=False)
    others = {k: v for k, v in options.items() if k != "interpolation"}
    return RefinedBetween(
        system, response.t, kept, interpolation, u0, v0, others, method, solve, rows
    )


def history(response, quantity: str) -> NDArray[np.float64]:
    """The samples of `quantity` of `response` (see `Response.history`)."""
    check_choice(quantity, "quantity", QUANTITIES)
    if quantity.endswith("_total"):
        return response.total(quantity[0])
    if quantity != "a_abs":
        return np.asarray(getattr(response, quantity))
    ground = response.info.get("ground")
    if ground is None:
        raise ValueError(
            "`quantity` 'a_abs' needs the ground motion: response.with_ground(ag, direction), "
            "or solve with supports="
        )
    ag, direction = ground
    return np.asarray(response.a) + direction[:, None] * ag[..., None, :]


def with_ground(response, ag, direction=None):
    """`response` knowing its ground motion (see `Response.with_ground`)."""
    record = as_finite_array(ag, "ag", copy=True)
    expected = response.t.shape if response.batch is None else (response.batch, response.t.size)
    if record.shape != expected:
        raise ValueError(f"`ag` has shape {record.shape}; expected {expected}")
    between = response.between
    if isinstance(between, BetweenSamples):
        r = np.array(influence_vector(direction, between.system.n_dof))
        M = between.system.dense("the ground motion")[0]
        drive = -(M @ r)[:, None] * record[..., None, :]
        force = between.samples() if record.ndim == 1 else between.held()
        scale = max(np.abs(drive).max(), np.finfo(float).tiny)
        if np.abs(np.asarray(force) - drive).max() > 1e-9 * scale:
            raise ValueError(
                "`ag` is not the ground motion of this response: its force is not -M r ag "
                "at the samples (give the `direction` r it was solved with)"
            )
    else:
        r = np.array(influence_vector(direction, response.n_dof))
    record.setflags(write=False)
    r.setflags(write=False)
    return response.with_info({"ground": (record, r)}).with_between(between)


def response_peaks(response, quantity: str, samples_only: bool):
    """(peaks, times) of `quantity` of `response` (see `Response.peaks`)."""
    values = history(response, quantity)
    between = response.between
    if _handed_over(between):  # a method's own response, not one of `specdyn.solve`
        between = None
    if samples_only or (between is None and response.method in SAMPLED_METHODS):
        size = np.abs(values)
        return size.max(axis=-1), response.t[size.argmax(axis=-1)]
    if between is None:
        raise ValueError(
            "this response carries no system and load to continue it between samples (made "
            "by hand?): use peaks(..., samples_only=True), or a response of specdyn.solve"
        )
    if isinstance(between, str):
        raise ValueError(
            f"no exact peaks between samples: {between}; use peaks(..., samples_only=True)"
        )
    if response.batch is not None:
        found = [response_peaks(response.case(b), quantity, False) for b in range(response.batch)]
        return np.stack([p for p, _ in found]), np.stack([w for _, w in found])
    if not isinstance(between, BetweenSamples):  # no finite state: a finer grid
        from specdyn.refined_peaks import refined_peaks

        peaks, times = refined_peaks(between, quantity, response.info.get("ground"))
        return at_least_the_samples(peaks, times, values, response.t)
    if quantity in between.impulses:
        raise ValueError(
            f"`quantity` {quantity!r} of this response holds impulses at the samples (the "
            "velocity jumps of a displacement record read as straight lines): it has no "
            "peak; give the acceleration record, or use `interpolation` 'zoh'"
        )
    if between.influence is not None:
        E, D = support_matrices(between, quantity)
    elif quantity.endswith("_total"):
        raise ValueError(f"`quantity` {quantity!r} is one of a multi-support response only")
    else:
        E, D = output_matrices(between.system, quantity)
    peaks, times = continuous_peaks(between, np.asarray(response.u), np.asarray(response.v), E, D)
    return at_least_the_samples(peaks, times, values, response.t)


def _handed_over(between) -> bool:
    """Whether `between` is what a solver hands `specdyn.solve` (a `ReducedForce`), not a
    continuation."""
    from specdyn.refined_peaks import ReducedForce

    return isinstance(between, ReducedForce)


def at_least_the_samples(peaks, times, values, t):
    """The peaks, never below the largest of the samples `values` themselves (which are
    points of the continuous response; the search evaluates them again, to round-off)."""
    size = np.abs(values)
    largest = size.max(axis=-1)
    below = largest > peaks
    peaks, times = np.where(below, largest, peaks), np.where(below, t[size.argmax(axis=-1)], times)
    return peaks, times


def continuous_peaks(
    between: BetweenSamples,
    u: NDArray[np.float64],
    v: NDArray[np.float64],
    E: NDArray[np.float64],
    D: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The largest absolute value of the outputs ``y = E x + D f`` (rows) over the continuous response,
    and the times where they are reached.

    Parameters
    ----------
    between : BetweenSamples
        The system and the load (one case): ``response.between`` of a solve.
    u, v : ndarray (n_dof, n_t)
        The response at the samples.
    E : ndarray (rows, 2 n_dof)
        The outputs' weights on the state ``[u; v]``.
    D : ndarray (rows, n_dof)
        The outputs' weights on the force.

    Returns
    -------
    peaks, times : ndarray (rows,)
        Each output's largest absolute value and a time where it is reached.

    Examples
    --------
    Released with a unit velocity, ``u = sin(10 t) / 10`` peaks at 0.1 between the samples
    (0.0841 and 0.0909 at the samples beside the first peak):

    >>> import numpy as np, specdyn as sd
    >>> t = np.arange(11) * 0.1
    >>> res = sd.solve(sd.System(1.0, 0.0, 100.0), t, np.zeros(11), v0=[1.0])
    >>> E, D = np.array([[1.0, 0.0]]), np.zeros((1, 1))
    >>> peaks, times = continuous_peaks(res.between, res.u, res.v, E, D)
    >>> round(float(peaks[0]), 9), bool(np.isclose(np.sin(10 * times[0]) ** 2, 1.0))
    (0.1, True)
    """
    E, D = _in_state(between, E, D)
    x = between.state(u, v)
    reading = reading_of(between, x)
    x = reading.sample_states
    t = between.t
    steps = t.size - 1
    dt = float(t[1] - t[0])
    count = max(1, int(np.ceil(reading.phase_rate * dt / MAX_PHASE_STEP)))
    h = dt / count
    # the samples themselves first
    y = E @ x + D @ reading.force_samples
    best = np.abs(y).max(axis=1)
    where = t[np.abs(y).argmax(axis=1)]
    # every node (step j, piece end m = 0..count) of every row, in time order
    index = np.arange(steps)
    nodes = np.empty((E.shape[0], steps, count + 1))
    for piece in range(count + 1):
        state, force = reading.at(index, np.full(steps, piece * h), same=True)
        nodes[:, :, piece] = np.abs(E @ state + D @ force)
    size = nodes.reshape(E.shape[0], -1)
    top = size.max(axis=1, keepdims=True)
    left = np.concatenate([np.full_like(top, -1.0), size[:, :-1]], axis=1)
    right = np.concatenate([size[:, 1:], np.full_like(top, -1.0)], axis=1)
    local = (size > left) & (size >= right) & (size >= (1 - MARGIN) * top) & (top > 0)
    row, node = np.nonzero(local)
    step, m = np.divmod(node, count + 1)
    # a maximum at a sample (the end of one step, the start of the next: equal nodes to
    # round-off) may lie on either side of it: search both steps' pieces beside it
    onward = (m == count) & (step + 1 < steps)
    back = (m == 0) & (step > 0)
    row = np.concatenate([row, row[onward], row[back]])
    step = np.concatenate([step, step[onward] + 1, step[back] - 1])
    m = np.concatenate([m, np.zeros(int(onward.sum()), dtype=int), np.full(int(back.sum()), count)])
    if row.size == 0:  # every node 0: the response is at rest
        return best, where
    low = np.maximum(m - 1, 0) * h
    high = np.minimum(m + 1, count) * h
    value, s, row, step = _golden(reading, E, D, row, step, low, high)
    order = np.lexsort((-value, row))
    first = order[np.flatnonzero(np.diff(row[order], prepend=-1) != 0)]
    found_row, found_value = row[first], value[first]
    larger = found_value > best[found_row]
    best[found_row[larger]] = found_value[larger]
    where[found_row[larger]] = t[step[first][larger]] + s[first][larger]
    return best, where


def _in_state(between: BetweenSamples, E, D):
    """E, D of an output given on [u; v] (width 2 n) in the state the response is continued
    in: the truncated modes' (`peak_forms.to_truncated`), or with memory terms zeros for the
    internal variables."""
    size = between.first_order()[0].shape[0]
    if between.influence is not None or E.shape[1] == size:
        return E, D
    if between.system.truncated:
        return peak_forms.to_truncated(between.system, E, D)
    return np.hstack([E, np.zeros((E.shape[0], size - E.shape[1]))]), D


def _golden(reading, E, D, row, step, low, high):
    """max ``|y|`` over [low, high] of each candidate (output `row`, in step `step`) by
    golden-section search on the exact y; candidates that fall behind their row's best
    are dropped on the way. Returns the values, their offsets s, rows and steps."""
    ratio = (np.sqrt(5.0) - 1.0) / 2.0

    def size(row, step, s):
        state, force = reading.at(step, s)
        return np.abs(np.einsum("qs,sq->q", E[row], state) + np.einsum("qp,pq->q", D[row], force))

    a, b = low.copy(), high.copy()
    c, d = b - ratio * (b - a), a + ratio * (b - a)
    fc, fd = size(row, step, c), size(row, step, d)
    for iteration in range(GOLDEN_STEPS):
        keep_left = fc >= fd  # the maximum is in [a, d]
        b = np.where(keep_left, d, b)
        a = np.where(keep_left, a, c)
        new = np.where(keep_left, b - ratio * (b - a), a + ratio * (b - a))
        value = size(row, step, new)
        c, d, fc, fd = (
            np.where(keep_left, new, d),
            np.where(keep_left, c, new),
            np.where(keep_left, value, fd),
            np.where(keep_left, fc, value),
        )
        if iteration == PRUNE_AFTER:
            # within 0.618^PRUNE_AFTER of two pieces of its maximum, each candidate's value
            # is within ~1e-5 of it: those well below their row's best cannot win
            current = np.maximum(fc, fd)
            leader = np.zeros(E.shape[0])
            np.maximum.at(leader, row, current)
            keep = current >= (1 - PRUNE_MARGIN) * leader[row]
            row, step, low, high, a, b, c, d, fc, fd = (
                x[keep] for x in (row, step, low, high, a, b, c, d, fc, fd)
            )
    # the ends of the bracket are nodes: never report less than them
    ends = np.stack([size(row, step, low), size(row, step, high), fc, fd])
    at = np.stack([low, high, c, d])
    pick = ends.argmax(axis=0)
    columns = np.arange(step.size)
    return ends[pick, columns], at[pick, columns], row, step
