"""The SAM with a complex frequency, for non-rational memory terms (Fractional, general g).

A system with terms that have no finite state space is solved in two parts:

1. A *surrogate* that the SAM solves exactly, on the same load and initial conditions:
   the same M, C, the rational memory terms, and each non-rational term replaced by its
   static share ``g_j(0) K_j`` (so that the surrogate's static stiffness is D(0)). It takes
   the initial conditions, the jumps and kinks of the force and everything that is not
   smooth.
2. The *remainder* ``r = u - u_s``, whose Laplace transform is, with
   ``B(s) = F(s) + M v0 - D(0) u0 / s`` and ``E(s) = sum_j (g_j(s) - g_j(0)) K_j`` over the
   non-rational terms (so that ``D_s = D - E``),

       R(s) = D(s)^-1 B(s) - D_s(s)^-1 B(s) = -D(s)^-1 E(s) D_s(s)^-1 B(s).

   r starts from rest (r(0) = r'(0) = 0) and is smooth; it is sampled by the inverse FFT of
   ``R`` on the line ``s = sigma + i w_n`` (the exponential window: the time-domain aliasing
   of the padded period T is damped by exp(-sigma T)), with the spectral aliasing of the
   samples summed over bands ``w_n + m w_s`` (Poisson's formula: the DFT of the samples
   ``r_k e^{-sigma t_k}`` is ``(1/dt) sum_m R(s_n + i m w_s)``) until a band adds nothing.

F(s) is the exact transform of the force as it is read (zero- or first-order hold,
or an exact piecewise-linear load; after the record the last value holds), at complex s;
for held samples it is made from the damped samples themselves, not from their differences
(`_held_spectra`: the transform of a record's slope changes is small at low frequencies and
would carry the round-off of the large terms it is made of, grown by 1 / s^2 and then by
exp(sigma t), the same in both evaluations and so unseen by the estimate).

``info["error_estimate"]`` (in u's units; ``info["error_estimates"]`` for u, v and a) comes
from a second evaluation with a smaller sigma, a finer alias grid and more alias bands: their
difference, extrapolated over the bands left out (from how fast the last ones fell off), times
a safety factor, plus the window's own round-off (eps |u| grown by exp(sigma t) to the end).

The alias bands' sums, smooth there, are evaluated on a coarse grid of bins and applied to
the load segment by segment of that grid (`_AliasGrid`), never interpolated to every bin as
matrices. Band 0 joins them on the segments where its interpolation is exact to round-off
(where D_s already matches D, or G is that smooth: `_Window._band_zero`) and is evaluated
bin by bin on the others (its resonances, the branch point of a fractional g at s = 0), in
blocks of bins that stay in the cache. Parts of the load that are the same at every bin (M v0,
the jump at t0 of a first-order hold) are applied at the grid points only (`_LoadParts`).

What depends on the model only (D and D_s, the alias grid, band 0's transfer at every bin,
each pair of alias bands' sums, the window's and the holds' factors) is kept in the plan
cache for the record's length, step and sigma (`_WindowPlans`), read-only like the SAM's
plans: a second record on the same model costs its load's part only.

The pieces are pure functions and classes in `specdyn.sam.laplace`, one concern a module:
the surrogate (`surrogate`), the loads' transforms (`transforms`), the alias grid
(`bands`), D(s) and G(s) (`stiffness`), small-matrix inverses (`inverse`) and the error
estimate (`estimate`); this module holds the window that puts them together.
"""

from __future__ import annotations

import warnings

import numpy as np
import scipy.fft

from specdyn._plans import plans_of
from specdyn.sam.laplace.bands import (
    CHECK_FRACTIONS,
    INTERPOLATION_RTOL,
    _AliasGrid,
    _padded_bins,
)
from specdyn.sam.laplace.estimate import (
    CHECK_SIGMA,
    CHECK_STRIDE_DIVISOR,
    WARN_RTOL,
    _decay,
    _extra,
    error_estimate,
)
from specdyn.sam.laplace.estimate import ROUNDOFF_FLOOR as ROUNDOFF_FLOOR
from specdyn.sam.laplace.estimate import ROUNDOFF_GROWTH as ROUNDOFF_GROWTH
from specdyn.sam.laplace.inverse import invert_batched as invert_batched
from specdyn.sam.laplace.inverse import invert_symmetric as invert_symmetric
from specdyn.sam.laplace.stiffness import ROUNDOFF, _frozen, _Model
from specdyn.sam.laplace.surrogate import surrogate
from specdyn.sam.laplace.transforms import (
    _force_coefficients,
    _held_factors,
    _held_spectra,
    _padded_rfft,
)
from specdyn.sam.laplace.transforms import _LoadParts as _LoadParts
from specdyn.system import System

#: The padded period is at least this many times the record, and at least MIN_PERIOD samples
#: (a short record's remainder goes on long after it: a longer period keeps its wrap small).
PAD_FACTOR = 1.5
MIN_PERIOD = 128
#: sigma is chosen so that exp(-sigma T) equals the round-off growth exp(sigma t_end) times
#: this relative accuracy of the remainder's spectrum.
SPECTRUM_ACCURACY = 1e-15
#: Alias bands are added until one changes the spectrum by less than this (relative); for
#: a short record (at most SHORT_BINS bins: its bands cost little) until less than
#: SHORT_BAND_TOLERANCE (the pairs of such a record can fall off unevenly: on 16 samples
#: with a dashpot in g, 9 pairs left 9e-10 of u that 18 did not show).
BAND_TOLERANCE = 1e-8
SHORT_BINS = 512
SHORT_BAND_TOLERANCE = 1e-12
MAX_BANDS = 32
#: The window's plans (`_WindowPlans`) are kept in the plan cache when band 0's transfer,
#: the largest of them, (n, n, bins) complex, takes at most this many bytes.
WINDOW_CACHE_BYTES = 2**25


def solve_window(
    system: System,
    t,
    dt,
    load,
    u0,
    v0,
    *,
    dofs,
    interpolation,
    workers,
    solve_surrogate,
    cache_bytes: int = WINDOW_CACHE_BYTES,
):
    """u, v, a (batch, n_out, n_t) and the info of the complex-frequency SAM (see module);
    the window's plans are kept with the model when band 0's transfer takes at most
    `cache_bytes` (else made afresh at each solve)."""
    if interpolation == "trig":
        raise ValueError(
            "`interpolation` 'trig' is not available for non-rational memory terms "
            "(Fractional, FrequencyDependent): the trigonometric interpolant never ends, so "
            "its transient has no exact form here; use interpolation 'foh' (straight lines "
            "between samples), 'zoh' or 'exact'"
        )
    base = surrogate(system, dt)
    response = solve_surrogate(base)
    n_out = t.size
    f = load.at(t)
    f = f if f.ndim == 3 else f[np.newaxis]
    u0, v0 = np.atleast_2d(u0), np.atleast_2d(v0)
    coefficients, reading = _force_coefficients(load, f, t, dt, interpolation)
    scale = np.array([np.abs(x).max(initial=0.0) for x in (response.u, response.v, response.a)])
    scale = np.maximum(scale, np.finfo(float).tiny)
    window = _Window(system, base, coefficients, u0, v0, n_out, dt, workers, reading, cache_bytes)
    n_pad = scipy.fft.next_fast_len(max(int(np.ceil(PAD_FACTOR * n_out)), MIN_PERIOD), real=True)
    sigma = np.log(1.0 / SPECTRUM_ACCURACY) / ((n_pad + n_out) * dt)
    remainder, decay, bands, stride = window.remainder(sigma, n_pad, scale)
    # the check: another sigma, a finer alias grid and more alias bands
    finer = max(1, stride // CHECK_STRIDE_DIVISOR)
    check, *_ = window.remainder(
        CHECK_SIGMA * sigma, n_pad, scale, bands=bands + _extra(bands), stride=finer
    )
    out = slice(None) if dofs is None else np.asarray(dofs)
    u, v, a = (
        x.reshape((-1,) + x.shape[-2:])[:, out] + r[:, out]
        for x, r in zip((response.u, response.v, response.a), remainder)
    )
    estimate = error_estimate(
        first=remainder[:, :, out],
        check=check[:, :, out],
        decay=decay,
        bands=bands,
        converged=bands < MAX_BANDS,
        growth=np.exp(sigma * dt * (n_out - 1)),
        scale=scale,
    )
    if estimate[0] > WARN_RTOL * scale[0]:
        warnings.warn(
            f"specdyn: the complex-frequency SAM's error estimate is {estimate[0] / scale[0]:.2g} "
            f"of the response's size after {bands} pairs of alias bands (a mode far above the "
            "Nyquist frequency, lightly damped, converges slowly): see info['error_estimate']; "
            "a shorter time step would help",
            RuntimeWarning,
            stacklevel=5,
        )
    info = {
        "error_estimate": float(estimate[0]),
        "error_estimates": {
            "u": float(estimate[0]),
            "v": float(estimate[1]),
            "a": float(estimate[2]),
        },
        "bands": bands,
        "path": "complex frequency",
    }
    return u, v, a, info


class _Window:
    """The remainder r, r', r'' by the exponential window (see the module)."""

    def __init__(
        self, system, base, coefficients, u0, v0, n_out, dt, workers, interpolation, cache_bytes
    ) -> None:
        self.plans = plans_of(system)
        self.model = self.plans.get((dt, "window model"), lambda: _Model(system, base))
        self.interpolation, self.cache_bytes = interpolation, cache_bytes
        self.coefficients, self.u0, self.v0 = coefficients, u0, v0
        self.n_out, self.dt, self.workers = n_out, dt, workers

    def remainder(self, sigma, n_pad, scale, bands=None, stride=None):
        """(r, r', r'') stacked (3, batch, n, n_out); the exponents p of the pairs' fall-off
        m^-p (3,); the pairs of bands summed: `bands` (on an alias grid of this `stride`),
        or until the next pair changes u and v by less than BAND_TOLERANCE (or
        SHORT_BAND_TOLERANCE) of `scale` (the sizes of u, v, a; on a grid chosen and
        checked here); the grid's stride."""
        on_grid_a, on_grid_b, off = self.coefficients
        n_out, dt = self.n_out, self.dt
        period = n_pad * dt
        bins = n_pad // 2 + 1
        omega = 2 * np.pi * np.arange(bins) / period
        n = self.model.M.shape[0]
        plans = _WindowPlans(self, sigma, cache=16 * n * n * bins <= self.cache_bytes)
        # the window exp(-sigma t) on the samples, and its inverse over dt
        damp, grow = plans.get(
            ("window",),
            lambda: (
                np.exp(-sigma * dt * np.arange(n_out)),
                np.exp(sigma * dt * np.arange(n_out)) / dt,
            ),
        )
        # P_A, P_B at s_n = sigma + i w_n (the same at every alias band: e^{-i m w_s tau_k} = 1),
        # with zero bins after the last up to a whole number of the alias grid's segments
        if on_grid_b is None:  # held samples
            reading = self.interpolation
            factors = plans.get(
                ("held", reading), lambda: _held_factors(reading, sigma, dt, n_pad, n_out)
            )
            spectra = _held_spectra(on_grid_a, reading, damp, factors, n_pad, self.workers)
        else:
            spectra = [_padded_rfft(x, damp, n_pad, self.workers) for x in (on_grid_a, on_grid_b)]

        def samples(spectrum):
            x = scipy.fft.irfft(spectrum[..., :bins], n=n_pad, axis=-1, workers=self.workers)
            return x[..., :n_out] * grow

        size = _padded_bins(bins)
        parts = self.model.load_parts(spectra, self.u0, self.v0)
        spectrum = np.zeros((3, parts.batch, parts.n, size), dtype=complex)
        grid, sums, sizes, count = self._alias_sums(
            plans, period, omega, spectrum, parts, scale, samples, bands, stride
        )
        # band 0 on the same grid where cubic interpolation holds (`_band_zero`), exactly on
        # the segments where it does not (resonances, the branch point of g at s = 0); the
        # whole is applied to the load in runs of segments that stay in the cache
        zero, exact, direct_transfer = plans.get(
            ("band zero", grid.stride), lambda: self._band_zero(sigma, grid, omega, plans.cache)
        )
        total = sums if zero is None else sums + zero
        # the steady parts' products at the grid points, for the segments where band 0 is
        # direct (the alias sums only) and where it is interpolated (with band 0's sums)
        steady = {
            bool(direct): grid.steady_products(sums if direct else total, parts)
            for direct in np.unique(exact)
        }
        for first, stop, direct in _runs(exact, _block_bins(parts.batch, n) // grid.stride or 1):
            segments = slice(first, stop)
            start, end = first * grid.stride, stop * grid.stride
            chosen = sums if direct else total
            part = grid.combine(chosen, parts, segments=segments, steady=steady[direct])
            spectrum[..., start:end].reshape(part.shape)[...] += part  # a view: whole segments
            block = slice(start, min(end, bins))
            if block.start >= block.stop:
                continue
            s = sigma + 1j * omega[block]
            if direct:
                G = (
                    self.model.transfer(s)
                    if direct_transfer is None
                    else direct_transfer[..., block]
                )
                term = _apply(G, self.model.load(s, parts, block, off))
            elif off is not None:  # knots between the samples: G of band 0 interpolated
                G = grid.interpolate(zero[2], segments)[..., : block.stop - block.start]
                term = _apply(G, self.model.off_grid_force(s, off)[:, None])
            else:
                continue
            for q in range(3):  # r, r', r'': s^q R(s)
                if q:
                    term *= s
                spectrum[q, ..., block] += term
        return samples(spectrum), _decay(sizes), count, grid.stride

    def _band_zero(self, sigma, grid, omega, whole):
        """Band 0's sums S_p = G(s) s^p, p = -2..2, at the grid's points (5, n, n, grid;
        None if no segment takes them), the segments (bool, segments) on which band 0 is
        evaluated exactly instead, and (if `whole`) G at every bin `omega` of those (zero
        elsewhere; else None: it is made block by block as it is applied). Exactly where
        cubic interpolation of an S_p misses its value at one of CHECK_FRACTIONS (the
        middle, and a point that a ripple commensurate with the middles cannot hide from,
        `specdyn.sam.laplace.bands`) of a segment by more than
        INTERPOLATION_RTOL of its largest on the band over the growth exp(sigma t_end) (an
        error in band 0, where the remainder is, reaches the last samples grown by that much) plus G's round-off there (ROUNDOFF |D_s^-1| |s|^p:
        where D and D_s agree, G is that round-off), and the segments next to those (a
        narrow peak between two middles)."""
        s = sigma + 1j * grid.omega
        G = self.model.transfer(s)
        inside = []  # (x, s, G, G's round-off) at each of CHECK_FRACTIONS of the segments
        for x in CHECK_FRACTIONS:
            s_x = sigma + 1j * grid.inside(x)
            G_x, compliance = self.model.transfer_and_compliance(s_x)
            inside.append((x, s_x, G_x, ROUNDOFF * np.abs(compliance).max(axis=(0, 1))))
        growth = np.exp(sigma * self.dt * (self.n_out - 1))
        powers = np.empty((5,) + G.shape, dtype=complex)
        exact = np.zeros(grid.segments, dtype=bool)
        sums: np.ndarray | None = None
        for power in (-2, 2, -1, 1, 0):  # the extremes first: most often the first to fail
            powers[power + 2] = G * s**power
            size = np.abs(powers[power + 2]).max(initial=0.0)
            for x, s_x, G_x, noise in inside:
                error = np.abs(grid.at(powers[power + 2], x) - G_x * s_x**power)
                exact |= error.max(axis=(0, 1)) > (
                    INTERPOLATION_RTOL * size / growth + noise * np.abs(s_x) ** power
                )
            if exact.all():
                break
        else:  # some segments take the sums: those next to the exact ones are exact too
            sums = powers
            exact[1:] |= exact[:-1].copy()
            exact[:-1] |= exact[1:].copy()
        if not whole:
            return sums, exact, None
        bins = omega.size
        transfer = np.zeros(G.shape[:2] + (bins,), dtype=complex)
        run = _block_bins(1, G.shape[0]) // grid.stride or 1
        for first, stop, direct in _runs(exact, run):
            block = slice(first * grid.stride, min(stop * grid.stride, bins))
            if direct and block.start < block.stop:
                transfer[..., block] = self.model.transfer(sigma + 1j * omega[block])
        return sums, exact, transfer

    def _alias_sums(self, plans, period, omega, spectrum, parts, scale, samples, bands, stride):
        """The alias bands: G is smooth there, so it is evaluated on a coarse grid of bins
        (checked) and summed as S_p = sum_m G(s_m) s_m^p, p = -2..2, pair by pair until a
        pair adds nothing (`remainder`), or all `bands` pairs at once; then
        sum_m s_m^q G(s_m) B(s_m) = S_(q+1) (P_A - D0 u0) + S_q P_B + S_(q+2) M v0
        (`_AliasGrid.combine`). Knots between the samples are not periodic over the bands:
        their part goes into `spectrum` band by band, here. Returns the grid, the sums
        (5, n, n, grid), the pairs' sizes (when the pairs are not given) and their number.
        What depends on the system only (the grid's stride, each pair's sums) comes from
        `plans`."""
        n, bins, sigma = self.model.M.shape[0], omega.size, plans.sigma
        omega_s = 2 * np.pi / self.dt
        if bands is None:  # a grid chosen and checked here
            stride = plans.get(
                ("stride",),
                lambda: self.model.alias_grid(sigma, period, bins, omega_s, MAX_BANDS).stride,
            )
        # else the check: a grid finer than the first's (checked), every pair at once
        grid = _AliasGrid(stride, bins, period)
        sums = np.zeros((5, n, n) + grid.omega.shape, dtype=complex)
        if bands is not None:
            if bands and plans.cache and self.coefficients[2] is None:  # the kept total
                return (
                    grid,
                    self._pair(plans, grid, bands, omega, spectrum)[1],
                    [np.zeros(3)],
                    bands,
                )
            # not kept (or with knots between the samples: their part band by band): at once
            sums += self._bands(sigma, grid, range(1, bands + 1), omega, spectrum)[0]
            return grid, sums, [np.zeros(3)], bands
        sizes = [np.zeros(3)]
        count, first = 0, None
        tolerance = SHORT_BAND_TOLERANCE if bins <= SHORT_BINS else BAND_TOLERANCE
        for count in range(1, MAX_BANDS + 1):
            pair, kept, change, rounding = self._pair(plans, grid, count, omega, spectrum)
            rounding = rounding and first is None
            if kept is None:
                sums += pair
            else:
                sums = kept
            if rounding:  # G within its round-off on all the pair's grid: nothing to measure
                sizes.append(np.zeros(3))
                if count >= 2:
                    break
                continue
            # the pair's size in time: the first such pair's u and v, measured, times how
            # much smaller this pair's sums are (for each of r, r', r'': the S_p that it
            # uses); the size of r'' counts only as a ratio (its fall-off): not measured
            if first is None:
                first_change = np.maximum(change, np.finfo(float).tiny)
                first = np.ones(3)
                run = _block_bins(parts.batch, n) // grid.stride or 1
                alias = grid.combined(pair, parts, orders=2, run=run)
                first[:2] = np.abs(samples(alias)).max(axis=(1, 2, 3), initial=0.0)
            ratio = change / first_change
            sizes.append(first * np.array([ratio[q : q + 3].max() for q in range(3)]))
            if count >= 2 and np.all(sizes[-1][:2] <= tolerance * scale[:2]):
                break
        return grid, sums, sizes, count

    def _pair(self, plans, grid, count, omega, spectrum):
        """The pair of bands +-`count`: its sums S_p (`_bands`), the sums of the pairs 1 ..
        `count` (None if not kept), the largest |S_p| of each p (5,), and whether G is within
        its round-off on it. Kept in `plans` where the knots are all on the samples (the
        sums depend on the system only; a solve then reads only the sums it uses); else
        made here, with the part of the knots between samples."""

        def build(kept):
            pair, rounding = self._bands(plans.sigma, grid, [count], omega, spectrum, ask=True)
            change = np.abs(pair).reshape(5, -1).max(axis=1)
            if not kept:
                return pair, None, change, rounding
            if count == 1:
                return pair, pair, change, rounding
            before = self._pair(plans, grid, count - 1, omega, spectrum)[1]
            return pair, before + pair, change, rounding

        if self.coefficients[2] is not None or not plans.cache:
            return build(False)
        return plans.get(("pair", grid.stride, count), lambda: build(True))

    def _bands(self, sigma, grid, pairs, omega, spectrum, ask=False):
        """S_p (5, n, n, grid), p = -2..2, summed over the pairs of bands m = +-k, k in
        `pairs`, G evaluated on all of them at once, and (if `ask`) whether G
        is within its round-off (ROUNDOFF |D_s^-1|) at every point; the part of the knots
        between samples (if any) added to `spectrum` band by band."""
        n, bins = self.model.M.shape[0], omega.size
        omega_s = 2 * np.pi / self.dt
        shifts = np.array([m for k in pairs for m in (k, -k)], dtype=float)
        s_m = sigma + 1j * (grid.omega[None, :] + omega_s * shifts[:, None])  # (bands, grid)
        G, compliance = self.model.transfer_and_compliance(s_m.ravel())
        rounding = False
        if ask:
            noise = ROUNDOFF * np.abs(compliance).max(axis=(0, 1))
            rounding = bool(np.all(np.abs(G).max(axis=(0, 1)) <= noise))
        G = G.reshape(n, n, shifts.size, -1)
        inverse = 1.0 / s_m
        powers = (inverse * inverse, inverse, None, s_m, s_m * s_m)  # s^-2 .. s^2
        out = np.empty((5, n, n, grid.omega.size), dtype=complex)
        for p, power in enumerate(powers):
            out[p] = G.sum(axis=2) if power is None else (G * power).sum(axis=2)
        off = self.coefficients[2]
        if off is not None:
            for b, m in enumerate(shifts):
                s_full = sigma + 1j * (omega + m * omega_s)
                G_full = grid.interpolate(G[:, :, b])[..., :bins]
                extra = _apply(G_full, self.model.off_grid_force(s_full, off)[:, None])[0]
                for q in range(3):
                    spectrum[q, ..., :bins] += extra * s_full**q
        return out, rounding


class _WindowPlans:
    """What an evaluation of the window needs that depends on the system, the record's
    length and step and sigma only (the alias grid's stride, band 0's transfer, each pair
    of alias bands' sums): kept in the system's plan store if `cache`
    (their arrays frozen: shared between threads, only read), else made afresh. Like the
    SAM's plans, they make a second record on the same model cheaper than the first."""

    def __init__(self, window: _Window, sigma: float, cache: bool) -> None:
        self.sigma, self.cache = sigma, cache
        self.plans = window.plans
        self.key = ("window", window.dt, window.n_out)

    def get(self, key: tuple, build):
        """build() under `key` (for this sigma)."""
        if not self.cache:
            return build()
        return self.plans.get(self.key + (self.sigma,) + key, lambda: _frozen(build()))


def _runs(flags, limit):
    """(first, stop, flag): the runs of equal `flags` (bool array), at most `limit` long."""
    edges = np.flatnonzero(np.diff(flags.astype(np.int8))) + 1
    bounds = np.concatenate([[0], edges, [flags.size]])
    for first, stop in zip(bounds[:-1], bounds[1:]):
        for start in range(int(first), int(stop), limit):
            yield start, min(start + limit, int(stop)), bool(flags[first])


def _apply(G, B):
    """G (n, n, bins) applied to B (n, batch, bins), bin by bin: (batch, n, bins)."""
    out = G[:, 0, None, :] * B[0][None]
    for j in range(1, G.shape[1]):
        out += G[:, j, None, :] * B[j][None]
    return out.transpose(1, 0, 2)


#: Band 0 is evaluated (and the alias sums applied) in blocks of BLOCK bins (their
#: temporaries stay in the cache), or up to LARGE_BLOCK for a few dofs and cases
#: (`_block_bins`: fewer, larger numpy operations; on 3 dofs and 2^14 samples about 9 %
#: faster).
BLOCK = 2048
LARGE_BLOCK = 8192


def _block_bins(batch: int, n: int) -> int:
    """Bins per block for `batch` cases of `n` dofs: BLOCK, or more (up to LARGE_BLOCK)
    while batch x n x bins stays within 3 x LARGE_BLOCK (its temporaries as small as one
    case of three dofs in LARGE_BLOCK bins)."""
    return max(BLOCK, min(LARGE_BLOCK, 3 * LARGE_BLOCK // (batch * n)))
