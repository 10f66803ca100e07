"""A `specdyn.frame.Frame` in time by the exponential window on its exact D(s), solving for
the load only: ``D(s)^-1 B(s)`` at every bin of every alias band summed, never D^-1.

Initial conditions. With the members' interiors in the static shape of the nodal u0 and
v0, ``u0 / s + v0 / s^2`` solves each member's transformed equation away from its ends
(that shape has no elastic force, its inertia is the initial-value terms), so that exactly

    U(s) = u0 / s + v0 / s^2 + W(s),
    D(s) W(s) = F(s) - K0 u0 / s - (K0 / s^2 + C0 / s) v0  (+ the ground's load, below),

K0 = D(0) the static stiffness and C0 the dashpots and Kelvin-Voigt damping eta_t K_e (the
forces of the particular solution at the nodes; a throw-off member's is zero). w starts
from rest.

Base excitation (``ground``: the supports' acceleration a_g(t) along `direction`). Every
support (fixed ux, uy) moves with the ground, and so do the far ends of the lumped springs
and dashpots. Relative to the rigid translation e d_g(t) of the whole frame (which strains
nothing), each member carries the distributed inertia load -rho A a_g e, whose nodal load is
``-[D_e(s) e] A_g(s) / s^2``; with ``D_e = (1 + s eta) K_e + s^2 M_e + R_e(s)`` and
``K_e e = 0`` that is exactly

    B_g(s) = -(M e + sum_k R_k(s) / s^2 P_k e) A_g(s)  (plus the lumped masses' -m e A_g),

frequency dependent (R_k = O(s^4), `specdyn.elements`): M e the consistent masses' share,
the rest what the members' distributed mass adds beyond it.

The window. The samples w_k e^{-sigma t_k} have the DFT ``(1 / dt) sum_m W(s_n + i m w_s)``
(Poisson), s_n = sigma + i w_n on the bins of the padded period; F(s) and A_g(s) are the
exact transforms of the records as read (zoh or foh; `specdyn.sam.laplace.transforms`),
whose parts P(s) are the same on every band. Band 0 and the pairs of alias bands +-m are
solved bin by bin (one LU of D per bin, the load's columns only), pair after pair until a
pair changes u by less than BAND_TOLERANCE of its size, and the pair before it did too or
was FALL_OFF times larger (at most MAX_PAIRS). The error
estimate: the pairs left out (`_tail`: extrapolated from the sums of dyadic blocks of pairs,
or with few pairs from the upper envelope of the pairs' sizes, which swing from one pair to
the next when echoes fall between samples), times a safety factor, plus the wrap-around
exp(-sigma T) and the round-off eps exp(sigma t_end) of the window, each times u's size.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.fft
from numpy.typing import NDArray

from specdyn.elements import SemiInfinite
from specdyn.frame_assembly import Assembly, assembly
from specdyn.sam.laplace.transforms import _held_factors, _held_spectra

#: A `specdyn.frame.Frame` (not imported: the frame imports this module).
Frame = Any

#: The padded period is at least PAD_FACTOR times the record and MIN_PERIOD samples;
#: sigma makes exp(-sigma T) = exp(sigma t_end) SPECTRUM_ACCURACY (wrap-around against
#: round-off growth).
PAD_FACTOR = 2.0
MIN_PERIOD = 128
SPECTRUM_ACCURACY = 1e-15
#: Pairs of alias bands are added until one changes u by less than BAND_TOLERANCE of its
#: size and the one before did too or was FALL_OFF times larger, at most MAX_PAIRS.
BAND_TOLERANCE = 1e-8
FALL_OFF = 10.0
MAX_PAIRS = 64
#: The estimated tail is taken ESTIMATE_SAFETY times (on 132 random frames, against the same
#: problem summed to 1024 pairs: converged series' errors at most 0.75 of the estimate).
ESTIMATE_SAFETY = 4.0
#: When MAX_PAIRS were summed without converging, the tail is estimated from the dyadic
#: blocks of pairs (`_tail`): their ratio, the larger of the last two, from MIN_BLOCK_RATIO
#: (0.5: pairs falling off no faster than m^-2, as a load's jumps make them; the ratios
#: swing from block to block where echoes fall between samples: measured 0.17-1.16 on a
#: rod under a step) to MAX_BLOCK_RATIO.
MIN_BLOCK_RATIO = 0.5
MAX_BLOCK_RATIO = 0.9
#: The pairs left out of a converged series are taken to fall off no faster than
#: m^-CONVERGED_DECAY (a response with kinks, as a continuous member's echoes make, has
#: pairs falling as m^-2 whose sizes swing so that a fit over the last pairs can find a far
#: steeper fall-off: a rod under a ramp sampled far more coarsely than its transit time
#: had 3.4 times the estimate left with the fit; an outside fuzz of 165 random frames had
#: its converged cases at up to 0.75 of the estimate).
CONVERGED_DECAY = 2.0
#: A RuntimeWarning when u's estimate is more than this fraction of u's size.
WARN_RTOL = 1e-6


@dataclass(frozen=True)
class Ground:
    """The supports' acceleration `record` (n_t,) along the global vector `direction`."""

    record: NDArray[np.float64]
    direction: NDArray[np.float64]  # (2,): (x, y)


@dataclass(frozen=True)
class WindowResult:
    """What `respond` found: u, v, a (batch, n_out, n_t) and the window's numbers."""

    u: NDArray[np.float64]
    v: NDArray[np.float64]
    a: NDArray[np.float64]
    n_pad: int
    pairs: int
    estimates: NDArray[np.float64]  # (3,): u, v, a


def static_and_damping(frame: Frame, model: Assembly):
    """K0 = D(0) and C0 (dashpots and eta_t K_e), (n, n) each."""
    width = model.coefficients.shape[0] - 3
    static = np.zeros(width + 3)
    damping = np.zeros(width + 3)
    start = 0
    for element in model.elements:
        count = element.patterns.shape[0]
        if not isinstance(element, SemiInfinite):  # no static stiffness, no particular force
            weights = element.static_coefficients()
            static[start : start + count] = weights
            damping[start : start + count] = element.eta * weights
        start += count
    static[width + 2] = 1.0  # springs
    damping[width + 1] = 1.0  # dashpots
    K0, C0 = (np.zeros((model.n, model.n)) for _ in range(2))
    K0[model.rows, model.columns] = static @ model.coefficients
    C0[model.rows, model.columns] = damping @ model.coefficients
    return K0, C0


def ground_patterns(frame: Frame, direction: NDArray[np.float64]):
    """(mass (n,), functions [(element, k)], vectors (count, n)): the ground's effective
    mass ``M e + sum R_k(s) / s^2 q_k`` (see the module) of a unit acceleration along
    `direction`, and e itself on the free dofs (n,)."""
    if frame._throw:
        raise ValueError(
            "`ground`: a frame with throw-off (semi-infinite) members cannot move with the "
            "ground as a whole (their mass is infinite)"
        )
    layout = frame._require_dofs()
    n = int((layout >= 0).sum())
    e_node = np.array([direction[0], direction[1], 0.0])
    e_free = np.zeros(n)
    for d in range(3):
        carried = layout[:, d] >= 0
        e_free[layout[carried, d]] = e_node[d]
    mass = np.zeros(n)
    vectors: dict = {}
    for member in frame._members:
        element = member.element
        index = frame._indices(layout, member.nodes)
        keep = index >= 0
        patterns = member.T.T @ element.patterns @ member.T  # (F, 6, 6) global
        q = patterns @ np.tile(e_node, 2)  # (F, 6)
        mass[index[keep]] += (element.mass_coefficients() @ q)[keep]
        for k in range(q.shape[0]):
            vector = vectors.setdefault((element, k), np.zeros(n))
            vector[index[keep]] += q[k, keep]
    for (node, d), value in frame._lumped["mass"].items():
        if layout[node, d] >= 0:
            mass[layout[node, d]] += value * e_node[d]
    keys = [key for key, vector in vectors.items() if np.any(vector)]
    stacked = np.array([vectors[key] for key in keys]).reshape(len(keys), n)
    return mass, keys, stacked, e_free


def respond(
    frame: Frame,
    t: NDArray[np.float64],
    forces: NDArray[np.float64] | None,
    u0: NDArray[np.float64],
    v0: NDArray[np.float64],
    rows: NDArray[np.int64],
    interpolation: str,
    ground: Ground | None = None,
    workers: int | None = None,
) -> WindowResult:
    """The frame's response at `t` (see the module): `forces` (batch, n, n_t) samples or
    None, `u0`, `v0` (batch, n), the output `rows`, the reading `interpolation` ('zoh' or
    'foh') of forces and ground record alike."""
    model = assembly(frame)
    n, n_t = model.n, t.size
    batch = u0.shape[0] if forces is None else forces.shape[0]
    dt = float(t[1] - t[0]) if n_t > 1 else 1.0
    n_pad = scipy.fft.next_fast_len(max(MIN_PERIOD, int(np.ceil(PAD_FACTOR * n_t))))
    n_pad += n_pad % 2
    period, t_end = n_pad * dt, (n_t - 1) * dt
    sigma = -np.log(SPECTRUM_ACCURACY) / (period + t_end)
    bins = n_pad // 2 + 1
    omega = 2 * np.pi * np.arange(bins) / period
    omega_s = 2 * np.pi / dt
    damp = np.exp(-sigma * dt * np.arange(n_t))
    factors = _held_factors(interpolation, sigma, dt, n_pad, n_t)

    def spectra(samples):  # P_A, P_B (batch, n, bins), constant parts broadcast
        p_a, p_b = _held_spectra(samples, interpolation, damp, factors, n_pad, workers)
        return tuple(
            x[..., :bins] if x.ndim == 3 else np.broadcast_to(x[..., None], x.shape + (bins,))
            for x in (p_a, p_b)
        )

    K0, C0 = static_and_damping(frame, model)
    # the parts of B over s and s^2 that are the same on every band: (bins, n, batch)
    over_s = np.broadcast_to((-(K0 @ u0.T) - C0 @ v0.T)[None], (bins, n, batch)).astype(complex)
    over_s2 = np.broadcast_to((-(K0 @ v0.T))[None], (bins, n, batch)).astype(complex)
    if forces is not None and forces.any():
        p_a, p_b = spectra(forces)
        over_s += p_a.transpose(2, 1, 0)
        over_s2 += p_b.transpose(2, 1, 0)
    drive = None
    if ground is not None:
        mass, keys, vectors, _ = ground_patterns(frame, ground.direction)
        g_a, g_b = spectra(ground.record[None, None])  # (1, 1, bins)
        drive = (mass, keys, vectors, g_a[0, 0], g_b[0, 0])

    def band(m):
        """W at the bins of band m, the output rows: (bins, n_out, batch), and s."""
        s = sigma + 1j * (omega + m * omega_s)
        inverse = 1.0 / s
        rhs = over_s * inverse[:, None, None] + over_s2 * (inverse * inverse)[:, None, None]
        if drive is not None:
            mass, keys, vectors, g_a, g_b = drive
            record = g_a * inverse + g_b * inverse * inverse  # A_g(s)
            effective = np.broadcast_to(mass, (s.size, n)).copy()
            if keys:
                shares = np.empty((s.size, len(keys)), dtype=complex)
                for j, (element, k) in enumerate(keys):
                    shares[:, j] = element.remainder(s)[k] * inverse * inverse
                effective = effective + shares @ vectors
            rhs = rhs - (effective * record[:, None])[..., None]
        return model.solve(s, rhs)[:, rows], s

    def samples(spectrum):  # (bins, n_out, batch) -> (batch, n_out, n_t)
        x = scipy.fft.irfft(spectrum, n=n_pad, axis=0, workers=workers)[:n_t]
        return x.transpose(2, 1, 0) * (np.exp(sigma * t - sigma * t[0]) / dt)

    W, s = band(0)
    totals = [W.copy(), W * s[:, None, None], W * (s * s)[:, None, None]]
    sizes: list[NDArray[np.float64]] = []
    blocks: list[NDArray[np.float64]] = []  # the sizes of the dyadic blocks' sums
    block = [np.zeros_like(x) for x in totals]
    # u's size from band 0 (w + u0 + v0 t: with v0 on a long record w nearly cancels
    # v0 t, and a tolerance on w's size would leave far more than BAND_TOLERANCE of u)
    first = samples(totals[0])
    ramp = u0[:, rows, None] + v0[:, rows, None] * (t - t[0])
    scale = max(np.abs(first + ramp).max(initial=0.0), np.finfo(float).tiny)
    size_w = np.abs(first).max(initial=0.0)
    pairs = 0
    for pairs in range(1, MAX_PAIRS + 1):
        change = [np.zeros_like(x) for x in totals]
        for m in (pairs, -pairs):
            W, s = band(m)
            for q in range(3):
                change[q] += W * s[:, None, None] ** q
        for q in range(3):
            totals[q] += change[q]
            block[q] += change[q]
        sizes.append(np.array([np.abs(samples(x)).max(initial=0.0) for x in change]))
        if pairs & (pairs - 1) == 0:  # the end of a dyadic block (2^(k-1), 2^k] of pairs
            blocks.append(np.array([np.abs(samples(x)).max(initial=0.0) for x in block]))
            block = [np.zeros_like(x) for x in totals]
        # the last pair small, and the one before it small too or far larger (sizes may
        # swing from one pair to the next by a few times: a low point is not convergence)
        small = BAND_TOLERANCE * scale
        if pairs >= 2 and sizes[-1][0] <= small:
            if sizes[-2][0] <= small or sizes[-2][0] >= FALL_OFF * sizes[-1][0]:
                break
    u, v, a = (samples(x) for x in totals)
    u += u0[:, rows, None] + v0[:, rows, None] * (t - t[0])
    v += v0[:, rows, None]
    estimates = _estimates(sizes, blocks, pairs, sigma, period, t_end, u, v, a, size_w)
    return WindowResult(u, v, a, n_pad, pairs, estimates)


def _envelope(sizes: NDArray[np.float64], first: int, last: int):
    """(m, size) of the largest pair in pairs first..last (1-based) of `sizes` (pairs, 3)."""
    window = sizes[first - 1 : last]
    at = np.argmax(window, axis=0)
    return first + at, window[at, np.arange(sizes.shape[1])]


def _tail(sizes, blocks, pairs: int) -> NDArray[np.float64]:
    """What the pairs of alias bands beyond the last one add to u, v, a (3,), estimated.

    After MAX_PAIRS pairs (not converged), from the sums of the dyadic blocks (2^(k-1), 2^k]
    of pairs (`blocks`: their sizes): the blocks fall off by a ratio r from one to the next
    (r = 2^(1-p) for pairs falling off as m^-p and adding up in phase; the same ratio where
    they add up out of phase, which a sum of the pairs' sizes would overstate many times),
    so that those beyond the last complete block add up to ``B r / (1 - r)`` (r bounded as
    the module's constants say). Converged before, from the upper envelope of the pairs'
    own sizes (`_envelope`: the largest of the last two pairs, against the largest of the
    two at the middle) falling off as m^-p, p at most CONVERGED_DECAY."""
    if pairs >= MAX_PAIRS and len(blocks) >= 2:
        ratios = [
            np.divide(later, earlier, out=np.zeros(3), where=earlier > 0)
            for earlier, later in zip(blocks[-3:-1], blocks[-2:])
        ]
        r = np.clip(np.max(ratios, axis=0), MIN_BLOCK_RATIO, MAX_BLOCK_RATIO)
        return ESTIMATE_SAFETY * blocks[-1] * r / (1.0 - r)
    sizes = np.asarray(sizes)
    width = min(2, pairs // 2) or 1
    m2, last = _envelope(sizes, pairs - width + 1, pairs)
    if pairs >= 2:
        m1, earlier = _envelope(sizes, max(1, pairs // 2 - width + 1), max(1, pairs // 2))
        with np.errstate(divide="ignore", invalid="ignore"):
            p = np.log(earlier / last) / np.log(m2 / m1)
        p = np.where(np.isfinite(p) & (m2 > m1), p, CONVERGED_DECAY)
    else:
        p = np.full(3, 1.5)
    p = np.clip(p, 1.5, CONVERGED_DECAY)
    return ESTIMATE_SAFETY * last * (m2 / pairs) ** p * pairs / (p - 1.0)


def _estimates(sizes, blocks, pairs, sigma, period, t_end, u, v, a, size_w=0.0):
    """u's, v's and a's error estimates (see the module): the alias bands left out
    (`_tail`, with its safety factor), plus the window's wrap-around and round-off, of u, v,
    a and (for u) of w (`size_w`, band 0's: larger than u's where v0 t cancels it)."""
    tail = _tail(sizes, blocks, pairs)
    sizes_now = np.array([np.abs(x).max(initial=0.0) for x in (u, v, a)])
    eps = np.finfo(float).eps
    roundoff = 4.0 * eps * np.exp(sigma * t_end) + 1e-13
    window = 3.0 * np.exp(-sigma * period) + roundoff
    estimates = tail + window * sizes_now
    estimates[0] += roundoff * size_w
    return estimates


def ground_motion(record: NDArray[np.float64], t: NDArray[np.float64], interpolation: str):
    """The ground's displacement, velocity and acceleration at `t`, from rest, for its
    acceleration `record` read as `interpolation` ('foh': straight lines; 'zoh': held)."""
    dt = t[1] - t[0] if t.size > 1 else 1.0
    a = record
    if interpolation == "foh":
        dv = dt * (a[:-1] + a[1:]) / 2
        v = np.concatenate([[0.0], np.cumsum(dv)])
        dd = dt * v[:-1] + dt * dt * (2 * a[:-1] + a[1:]) / 6
    else:
        v = np.concatenate([[0.0], np.cumsum(dt * a[:-1])])
        dd = dt * v[:-1] + dt * dt * a[:-1] / 2
    d = np.concatenate([[0.0], np.cumsum(dd)])
    return d, v, a.copy()
