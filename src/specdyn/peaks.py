"""The peaks of oscillators' continuous responses, not only of their samples.

Between two samples the response of an oscillator is known exactly from its state at the
first one (`specdyn.sam.formulas.step_response`: the matrix exponential over part of a
step, and the force read as the record is read). A step is cut into pieces short enough
(omega h <= MAX_PHASE_STEP) that each of u, v and a_abs has at most two extrema in a piece,
located by the signs of its first two derivatives at the ends of the piece and found by
Newton's method on the exact derivatives, safeguarded by bisection.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from specdyn._blas import matmul_new
from specdyn.sam.formulas import step_response
from specdyn.sam.oscillators import OscillatorStates

#: Steps are cut into pieces with omega h <= this (then the derivative of each of u, v and
#: a_abs turns at most once in a piece: see `_interior_extrema`).
MAX_PHASE_STEP = 1.0
#: The samples are searched a block of oscillators at a time, of about this many bytes per
#: array (so that the block stays in the processor's cache).
CHUNK_BYTES = 2**20
#: The root of the derivative is found to this fraction of the piece: at an extremum the
#: value's error is quadratic in the root's, (omega h ROOT_TOLERANCE)^2 / 2 < 1e-12.
ROOT_TOLERANCE = 1e-6
#: At most this many safeguarded Newton steps on the exact derivative.
MAX_NEWTON_STEPS = 40
#: The bound that says where |a_abs| may be near its largest is lowered by this fraction of
#: the values it is made of (a_abs is rounded; its rounding is a few eps of them).
SAFETY_MARGIN = 1e-12
#: A block's rows whose screen keeps more than this fraction of the nodes for a quantity
#: are screened piece by piece (`_local_screen`).
LOOSE_FRACTION = 1 / 16
#: Where omega s is below this (a slow oscillator, or the start of a piece), the responses
#: to the force and its ramp over s come from their power series (`_force_response`): the
#: closed form's round-off there is eps / (omega s)^2 and eps / (omega s)^3 of them.
SERIES_PHASE = 0.05
#: ... and where c s is at most this (the series' terms then fall below 1e-17 of the first
#: within 60 terms, after growing by at most 8^8 / 8! ~ 400).
SERIES_DAMPING = 8.0


def pieces_per_step(omega, dt):
    """Pieces each step is cut into, per oscillator: omega h <= MAX_PHASE_STEP."""
    return np.maximum(1, np.ceil(omega * dt / MAX_PHASE_STEP)).astype(int)


def _force_response(omega, c, s, h):
    """`specdyn.sam.formulas.step_response`, with the displacements r0u (unit force) and
    r1u (the ramp t / h) from their power series where omega s < SERIES_PHASE and
    c s <= SERIES_DAMPING: there the closed form cancels digits (for a period of 1e4 s
    and a step of 0.02 s, r1u kept none).

    q = sum a_k s^k from rest obeys (k + 2)(k + 1) a_k+2 = f_k - c (k + 1) a_k+1 - w^2 a_k,
    with f = 1 (a_2 = 1/2) or f = t / h (a_3 = 1 / (6 h)).
    """
    phi, (r0u, r0v), (r1u, _) = step_response(omega, c, s, h)
    omega, c, s, h = np.broadcast_arrays(omega, c, s, h)
    near = (omega * s < SERIES_PHASE) & (c * s <= SERIES_DAMPING)
    if near.any():
        w2s2, cs = (omega[near] * s[near]) ** 2, c[near] * s[near]
        # the terms a_k s^k, from k = 2 (the force) and k = 3 (the ramp)
        series = []
        for first, start in ((2, 0.5 * s[near] ** 2), (3, s[near] ** 3 / (6 * h[near]))):
            older, old = np.zeros_like(start), start
            total = start.copy()
            for k in range(first - 1, first + 59):  # the term of power k + 2 from k + 1, k
                new = -(cs * (k + 1) * old + w2s2 * older) / ((k + 2) * (k + 1))
                total += new
                # two terms in a row (without damping every other term is 0)
                if np.all(np.abs(new) + np.abs(old) <= 1e-17 * np.abs(total)):
                    break
                older, old = old, new
            series.append(total)
        r0u, r1u = r0u.copy(), r1u.copy()
        r0u[near], r1u[near] = series
    return phi, (r0u, r0v), (r1u, r0u / h)


class PeakSearch:
    """The peaks of |u|, |v| and |a_abs| = |c v + omega^2 u| of m oscillators over their
    continuous responses, from their exact states at the samples, given a block of
    oscillators at a time (`add`, while the block is in the processor's cache); `finish`
    finds the interior extrema of every block's pieces at once.

    Parameters
    ----------
    m : int
        The number of oscillators.
    loose_fraction : float, optional
        Rows whose screen keeps more than this fraction of the nodes are screened piece by
        piece (default `LOOSE_FRACTION`; 0: every row, inf: none), the same peaks either way.
    """

    def __init__(self, m: int, *, loose_fraction: float = LOOSE_FRACTION) -> None:
        self.peaks = np.zeros((3, m))
        self.searched: list[_Pieces] = []
        self.loose_fraction = loose_fraction

    def add(self, states: OscillatorStates) -> None:
        """The largest samples of the oscillators `states.index`, and the pieces that may
        hold larger values; the oscillators of a block come ordered by `pieces_per_step`."""
        omega, c, dt = states.omega, states.c, states.dt
        n = states.u.shape[1]
        counts, starts = np.unique(pieces_per_step(omega, dt), return_index=True)
        for count, first, stop in zip(counts, starts, list(starts[1:]) + [omega.size]):
            rows = max(1, CHUNK_BYTES // (8 * count * n))
            force = _Force(states.force, count, dt, states.ramp)
            for start in range(first, stop, rows):
                block = slice(start, min(start + rows, stop))
                w, cc = omega[block], c[block]
                u, v = _refined(states.u[block], states.v[block], force, dt, w, cc, count)
                found, pieces = _sample_peaks(
                    u, v, force, dt / count, w, cc, loose_fraction=self.loose_fraction
                )
                index = states.index[block]
                self.peaks[:, index] = found
                self.searched.append(pieces.renumbered(index))

    def finish(self) -> NDArray[np.float64]:
        """The peaks (3, m)."""
        pieces = _Pieces.join(self.searched)
        for part, values in _interior_extrema(pieces):
            np.maximum.at(self.peaks, (part.which, part.osc), np.abs(values))
        self.searched = []
        return self.peaks


def fine_states(states: OscillatorStates):
    """The oscillators `states` on grids fine enough that each step is one piece: for each
    group of the same `pieces_per_step` (K), a block of them at a time, their exact states
    at K nodes per step, the force read there as the record is, and the step dt / K.

    `PeakSearch.add` finds the same peaks from these (with nothing left to refine): where
    many responses are combinations of the same states (rotated spectra), the refinement
    is made once for all of them.
    """
    omega, c, dt = states.omega, states.c, states.dt
    n = states.u.shape[1]
    counts, starts = np.unique(pieces_per_step(omega, dt), return_index=True)
    for count, first, stop in zip(counts, starts, list(starts[1:]) + [omega.size]):
        rows = max(1, CHUNK_BYTES // (8 * count * n))
        force = _Force(states.force, count, dt, states.ramp)
        for start in range(first, stop, rows):
            block = slice(start, min(start + rows, stop))
            w, cc = omega[block], c[block]
            u, v = _refined(states.u[block], states.v[block], force, dt, w, cc, count)
            index = states.index[block]
            yield OscillatorStates(index, u, v, w, cc, force.g, states.ramp, dt / count)


class _Force:
    """The force of a record on a grid of `count` pieces per step, read as the record is
    read (straight lines between samples, `ramp`, or held samples), made once for every
    block of oscillators on that grid: its values `g` and `slope` at the grid's nodes and
    pieces, their largest sizes, and the rows (f_r, f_r+1 - f_r) of the coarse steps."""

    def __init__(self, force, count, dt, ramp) -> None:
        n = force.size
        size = count * (n - 1) + 1
        if count == 1:
            self.g = force
        elif ramp:
            self.g = np.interp(np.arange(size) / count, np.arange(n), force)
        else:
            self.g = np.concatenate([np.repeat(force[:-1], count), force[-1:]])
        h = dt / count
        self.slope = np.diff(self.g) / h if ramp else np.zeros(size - 1)
        self.largest = np.abs(self.g).max()
        self.fastest = np.abs(self.slope).max(initial=0.0)
        self.steps = np.stack([force[:-1], np.diff(force) if ramp else np.zeros(n - 1)])


def _refined(u, v, force: _Force, dt, omega, c, count):
    """The exact states u, v (m, K (n - 1) + 1) on a grid of K = `count` pieces per step,
    under the record's `force`."""
    m, n = u.shape
    if count == 1:
        return u, v
    size = count * (n - 1) + 1
    fine_u, fine_v = np.empty((m, size)), np.empty((m, size))
    fine_u[:, ::count], fine_v[:, ::count] = u, v
    # the force's part of the state: one product with the shared rows (f_r, f_r+1 - f_r)
    shared = force.steps
    u0, v0 = u[:, :-1], v[:, :-1]
    for j in range(1, count):
        (p11, p12, p21, p22), r0, r1 = _force_response(omega, c, np.full(m, j * dt / count), dt)
        for fine, (row_u, row_v), g0, g1 in (
            (fine_u, (p11, p12), r0[0], r1[0]),
            (fine_v, (p21, p22), r0[1], r1[1]),
        ):
            state = matmul_new(np.stack([g0, g1], axis=1), shared, float)
            state += row_u[:, None] * u0
            state += row_v[:, None] * v0
            fine[:, j::count] = state
    return fine_u, fine_v


def _sample_peaks(u, v, force: _Force, h, omega, c, *, loose_fraction=LOOSE_FRACTION):
    """The largest |u|, |v|, |a_abs| at the nodes (3, m) of states u, v (m, p) on a grid of
    step h, under the `force` on that grid; and the pieces that may hold a larger interior
    extremum (`_Pieces`).

    Within a piece, y differs from the straight line through its ends by at most
    (h^2 / 8) max|y''| (`_allowance`), so a piece can hold a value larger than the largest
    sample only if an end is within that allowance of it: only those pieces are searched.

    |a_abs| = |c v + omega^2 u| is not made at every node: it is at most c max|v| +
    omega^2 |u|, so that it can come within the allowance of its largest value only where
    |u| is at least (A - allowance - c max|v|) / omega^2, A its value where |u| is largest
    (a lower bound of its largest). Those nodes are found with u's own, and a_abs is made
    only there.
    """
    g, slope = force.g, force.slope
    m, p = u.shape
    rows = np.arange(m)
    size_u, size_v = np.abs(u), np.abs(v)
    top = size_u.argmax(axis=1)
    peak_u, peak_v = size_u[rows, top], size_v.max(axis=1)
    w2 = omega**2
    bounds = (force.largest, force.fastest, _turning_factor(omega, c, h))
    # a_abs at u's largest (a lower bound of its largest) and an upper bound of its largest
    low_a = np.abs(v[rows, top] * c + u[rows, top] * w2)
    allowance = _allowance(peak_v, w2 * peak_u + c * peak_v, h, w2, c, bounds)
    reach = (low_a - allowance[2] - c * peak_v) / w2
    reach -= SAFETY_MARGIN * (peak_u + c * peak_v / w2)  # for the rounding of a_abs
    candidates = np.flatnonzero(size_u >= np.minimum(peak_u - allowance[0], reach)[:, None])
    row, node = np.divmod(candidates, p)
    size_a = np.abs(v[row, node] * c[row] + u[row, node] * w2[row])
    # every row holds a candidate (its largest |u|), and the candidates come row by row
    peak_a = np.maximum.reduceat(size_a, np.searchsorted(row, rows))
    peaks = np.stack([peak_u, peak_v, peak_a])
    threshold = peaks - _allowance(peak_v, peak_a, h, w2, c, bounds)
    hot = np.concatenate(
        [
            candidates[size_u.ravel()[candidates] >= threshold[0, row]],
            m * p + np.flatnonzero(size_v >= threshold[1][:, None]),
            2 * m * p + candidates[size_a >= threshold[2, row]],
        ]
    )
    # rows whose screen keeps many nodes (heavily damped: the bounds over the whole record
    # are loose for them) are screened piece by piece, by the bound below, instead
    counts = np.bincount(hot // p, minlength=3 * m).reshape(3, m)
    loose = np.flatnonzero(counts.max(axis=0) > loose_fraction * p)
    if loose.size:
        is_loose = np.zeros(m, dtype=bool)
        is_loose[loose] = True
        hot = hot[~is_loose[(hot // p) % m]]
    which, osc, piece = _screened_pieces(hot, m, p)
    if loose.size:
        turning = bounds[2][loose]
        states = (u[loose], v[loose], g, slope, h, omega[loose], c[loose], turning)
        which_l, row, piece_l = _local_screen(*states, peaks[:, loose])
        which = np.concatenate([which, which_l])
        osc = np.concatenate([osc, loose[row]])
        piece = np.concatenate([piece, piece_l])
    ends = (u[osc, piece], v[osc, piece], u[osc, piece + 1], v[osc, piece + 1])
    pieces = _Pieces.make(osc, which, omega, c, ends, g[piece], slope[piece], h)
    # y'' is a free response of the oscillator in a piece (the force is linear there), so
    # |y| <= the larger end + (h^2 / 8) turning factor max(|y''| at the ends): a piece that
    # cannot exceed the largest sample needs no search
    start, end = pieces.ends()
    bound = _piece_bound(start[0], end[0], start[2], end[2], (h * h / 8) * bounds[2][osc])
    return peaks, pieces.select(bound > peaks[which, osc])


def _local_screen(u, v, g, slope, h, omega, c, turning, best):
    """(quantity, row, piece) of the pieces of states u, v (k, p) (oscillators omega, c,
    turning factors `turning`) that may hold a value of |u|, |v| or |a_abs| above `best`
    (3, k): |y| at the larger end + (h^2 / 8) turning max(|y''| at the ends), the bound of
    `_sample_peaks` made for every piece from its ends."""
    w2, cc = (omega**2)[:, None], c[:, None]
    ends = []
    end_force = g[:-1] + slope * h
    for uu, vv, force in ((u[:, :-1], v[:, :-1], g[:-1]), (u[:, 1:], v[:, 1:], end_force)):
        a, jerk, _ = _state_derivatives(uu, vv, force, slope, w2, cc)
        ends.append(((uu, a), (vv, jerk), (cc * vv + w2 * uu, cc * jerk + w2 * a)))
    factor = (h * h / 8) * turning[:, None]
    found = []
    for q in range(3):
        (y0, curvature0), (y1, curvature1) = ends[0][q], ends[1][q]
        bound = _piece_bound(y0, y1, curvature0, curvature1, factor)
        row, piece = np.nonzero(bound > best[q][:, None])
        found.append((np.full(row.size, q), row, piece))
    which, row, piece = (np.concatenate(x) for x in zip(*found))
    return which, row, piece


def _piece_bound(y0, y1, curvature0, curvature1, factor):
    """The largest |y| a piece can hold: the larger of |y| at its ends plus `factor`
    ((h^2 / 8) times the turning factor) times the larger |y''| at its ends."""
    bound = np.maximum(np.abs(y0), np.abs(y1))
    bound += factor * np.maximum(np.abs(curvature0), np.abs(curvature1))
    return bound


def _state_derivatives(u, v, g, slope, w2, c):
    """a, a' and a'' of oscillators (omega^2 = w2, c) in the state u, v under the force g,
    linear at the rate `slope` (then a''' = -c a'' - omega^2 a')."""
    a = g - c * v - w2 * u
    jerk = slope - c * a - w2 * v
    return a, jerk, -c * jerk - w2 * a


def _allowance(peak_v, peak_a, h, w2, c, bounds):
    """How much |u|, |v| and |a_abs| (3, m) can exceed the larger end of a piece: (h^2 / 8)
    max|y''| over the piece, with y'' = a, a' and a_abs'' bounded from the largest |v| and
    |a_abs| at the nodes, and from the `bounds` (largest |force|, largest |slope|, the
    turning factor: y'' is a free response of the oscillator in the piece, so that it is
    at most `_turning_factor` times its larger end). Grows with `peak_v` and `peak_a`."""
    force, rate, turning = bounds
    accel = force + peak_a  # |a| = |g - (c v + w^2 u)|
    jerk = rate + c * accel + w2 * peak_v  # |a'| = |g' - c a - w^2 v|
    curvature = np.stack([accel, jerk, w2 * accel + c * jerk])
    return (h * h / 8) * turning * curvature


def _screened_pieces(hot, m, p):
    """(quantity, oscillator, piece) of the pieces next to the `hot` nodes (ascending flat
    indices into (3, m, p): quantity, oscillator, node), each piece once."""
    node = hot % p
    after = hot[node < p - 1]  # the pieces after and before each such node, each once
    before = hot[(node > 0) & (np.diff(hot, prepend=-2) != 1)] - 1
    flat = np.concatenate([after, before])
    row, piece = np.divmod(flat, p)
    which, osc = np.divmod(row, m)
    return which, osc, piece


def _turning_factor(omega, c, h):
    """A bound of max |f| / max(|f(0)|, |f(h)|) over [0, h] for every free response f of
    the oscillator (omega h <= 1): under-damped, f = e^{-zeta omega s} R cos(omega_d s + p)
    and a sinusoid's segment of phase omega_d h < pi exceeds its larger end by at most
    1 / cos(omega_d h / 2), so the factor is e^{zeta omega h} / cos(omega_d h / 2);
    otherwise f = e^{lam1 s} (A + B e^{(lam2 - lam1) s}) or e^{lam s} (A + B s), whose
    second factor is monotone: e^{|lam1| h}, lam1 the slower characteristic value."""
    mean = 0.5 * c
    damped2 = omega**2 - mean**2
    under = damped2 > 0
    omega_d = np.sqrt(np.where(under, damped2, 0.0))
    slow = mean - np.sqrt(np.where(under, 0.0, -damped2))  # |lam1| for zeta >= 1
    with np.errstate(over="ignore"):
        return np.where(under, np.exp(mean * h) / np.cos(0.5 * omega_d * h), np.exp(slow * h))


@dataclass(frozen=True)
class _Pieces:
    """Pieces searched for an interior extremum, pair by pair: the oscillator (`osc`,
    omega, c), the quantity (`which`: 0 u, 1 v, 2 a_abs) as y = e0 u + e1 v, the states
    (u0, v0) and (u1, v1) at the start and end of the piece, the force (g0, slope) at its
    start, and its length h."""

    osc: NDArray[np.intp]
    which: NDArray[np.intp]
    omega: NDArray[np.float64]
    c: NDArray[np.float64]
    e0: NDArray[np.float64]
    e1: NDArray[np.float64]
    u0: NDArray[np.float64]
    v0: NDArray[np.float64]
    u1: NDArray[np.float64]
    v1: NDArray[np.float64]
    g0: NDArray[np.float64]
    slope: NDArray[np.float64]
    h: NDArray[np.float64]

    @staticmethod
    def make(osc, which, omega, c, ends, g0, slope, h) -> _Pieces:
        """Pieces of oscillators `osc` (of omega, c), quantities `which`, between the
        states `ends` (u0, v0, u1, v1), under forces g0 + slope s, all of length h."""
        w, cc = omega[osc], c[osc]
        e0 = np.choose(which, [np.ones(osc.size), np.zeros(osc.size), w**2])
        e1 = np.choose(which, [np.zeros(osc.size), np.ones(osc.size), cc])
        u0, v0, u1, v1 = ends
        return _Pieces(osc, which, w, cc, e0, e1, u0, v0, u1, v1, g0, slope, np.full(osc.size, h))

    def select(self, keep) -> _Pieces:
        return _Pieces(*(getattr(self, name)[keep] for name in self.__dataclass_fields__))

    def renumbered(self, index) -> _Pieces:
        """The same pieces with oscillator k numbered index[k]."""
        return dataclasses.replace(self, osc=index[self.osc])

    @staticmethod
    def join(parts: list[_Pieces]) -> _Pieces:
        names = _Pieces.__dataclass_fields__
        return _Pieces(*(np.concatenate([getattr(p, name) for p in parts]) for name in names))

    def at(self, s):
        """y and its first three derivatives at s into each piece."""
        (p11, p12, p21, p22), (r0u, r0v), (r1u, r1v) = _force_response(
            self.omega, self.c, s, self.h
        )
        ramp = self.slope * self.h
        u = p11 * self.u0 + p12 * self.v0 + r0u * self.g0 + r1u * ramp
        v = p21 * self.u0 + p22 * self.v0 + r0v * self.g0 + r1v * ramp
        return self._derivatives(u, v, self.g0 + self.slope * s)

    def ends(self):
        """`at` the start and at the end of each piece, from the states there."""
        start = self._derivatives(self.u0, self.v0, self.g0)
        return start, self._derivatives(self.u1, self.v1, self.g0 + self.slope * self.h)

    def _derivatives(self, u, v, g):
        """y and its first three derivatives from the state u, v under the force g."""
        a, jerk, snap = _state_derivatives(u, v, g, self.slope, self.omega**2, self.c)
        e0, e1 = self.e0, self.e1
        return e0 * u + e1 * v, e0 * v + e1 * a, e0 * a + e1 * jerk, e0 * jerk + e1 * snap


def _interior_extrema(pieces: _Pieces) -> list[tuple[_Pieces, NDArray[np.float64]]]:
    """The values of y at its extrema inside the pieces, as (pieces, values) parts.

    Within a piece y' is a damped sinusoid of the oscillator plus a constant (it obeys the
    oscillator's equation with a constant force: the force is linear there), and with
    omega h <= 1 the sinusoid turns at most once: y'' has at most one root, and y' at most
    two. So a piece holds one extremum of y where y' changes sign between its ends, and two
    where it does not but y'' does and y' at the root of y'' has the other sign.
    """
    zero, h = np.zeros(pieces.h.size), pieces.h
    start, end = (list(x) for x in pieces.ends())
    # where y' is 0 at an end (from rest, at t0), the way it leaves: the sign of y'' there
    tiny = np.finfo(float).tiny
    start[1] = np.where(start[1] == 0, tiny * np.sign(start[2]), start[1])
    end[1] = np.where(end[1] == 0, -tiny * np.sign(end[2]), end[1])
    parts = []
    one = start[1] * end[1] < 0
    if one.any():
        part = pieces.select(one)
        parts.append((part, _root(part, 1, zero[one], h[one], start[1][one], end[1][one])[1]))
    turning = ~one & (start[2] * end[2] < 0)
    if turning.any():
        part = pieces.select(turning)
        low, high = start[1][turning], end[1][turning]
        root, there = _root(part, 2, zero[turning], h[turning], start[2][turning], end[2][turning])
        two = there * low < 0  # y' at the root of y'' (its extremum) has the other sign
        if two.any():
            part = part.select(two)
            root, low, high, there = root[two], low[two], high[two], there[two]
            parts.append((part, _root(part, 1, np.zeros(root.size), root, low, there)[1]))
            parts.append((part, _root(part, 1, root, part.h, there, high)[1]))
    return parts


def _root(pieces: _Pieces, order, low, high, f_low, f_high):
    """The root s of the derivative of y of this order in (low, high), where it changes
    sign once (f_low, f_high at the ends), and there the derivative one order lower.

    Newton on the exact derivatives, safeguarded by bisection, from the chord's root; each
    stops when its root is known to ROOT_TOLERANCE of its piece (its last step, or its
    bracket, is that short). The returned lower derivative is where last evaluated, within
    ROOT_TOLERANCE h of the root: for order 1, the value y at its extremum, where y is
    stationary (its error quadratic in that distance).
    """
    low, high = low.copy(), high.copy()
    s = low + (high - low) * f_low / (f_low - f_high)
    sign_low = np.sign(f_low)
    lower = np.empty(s.size)
    active = np.arange(s.size)
    part = pieces
    for _ in range(MAX_NEWTON_STEPS):
        k = active
        derivatives = part.at(s[k])
        lower[k] = derivatives[order - 1]
        f, df = derivatives[order], derivatives[order + 1]
        same = np.sign(f) == sign_low[k]
        low[k] = np.where(same, s[k], low[k])
        high[k] = np.where(same, high[k], s[k])
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = s[k] - f / df
        inside = np.isfinite(newton) & (newton >= low[k]) & (newton <= high[k])
        moved = np.where(inside, newton, 0.5 * (low[k] + high[k]))
        tolerance = ROOT_TOLERANCE * pieces.h[k]
        converged = (np.abs(moved - s[k]) <= tolerance) | (f == 0)
        converged |= high[k] - low[k] <= tolerance
        s[k] = moved
        active = k[~converged]
        if active.size == 0:
            break
        part = part.select(~converged)
    return s, lower
