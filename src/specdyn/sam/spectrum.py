"""The per-load work of the SAM: the force's spectrum and the response being accumulated.

Everything here depends on the load; what depends on the system and the grid only comes
from the plans (`specdyn.sam.plans`) and is only read.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.fft

from specdyn import kernels
from specdyn._blas import gemm_into, matmul_new
from specdyn._exact import expm_stack, foh_coefficients, group_steps
from specdyn.sam.formulas import hermitian_sum
from specdyn.sam.grid import Grid

#: Elements of the temporaries of `add_transients`: small enough to stay in cache.
PROJECTION_BLOCK = 2**15
#: The rows that carry a force are found from this many first samples where they can.
FIRST_SAMPLES = 64
#: From this many load cases the transients of a mode are added by one product over its
#: cases (measured: 2.5 times faster for 21 cases, slower for one or two).
BATCHED_TRANSIENTS = 4


class Spectrum:
    """The force's spectrum and the response spectra being accumulated (rfft bins).

    Layout: modes or dofs first, then the batch of load cases, then bins (or samples), so
    that mapping modes to dofs is one matrix product over all cases. The modal spectra of
    each group of modes are mapped to the output dofs as they are added, so that the only
    arrays of size n_t are those of the output dofs.
    """

    def __init__(self, grid: Grid, t, f, interpolation, exact_load, out, workers, basis=None):
        self.grid = grid
        self.t, self.dt, self.f = t, grid.dt, f
        self.n = grid.n
        self.omega, self.back = grid.omega, grid.back
        self.interpolation = interpolation
        self.exact_load = exact_load
        self.out = out
        self.workers = workers
        # Eq. (31a): spectra of the force, of the dofs that carry one
        by_dof = np.moveaxis(f, 0, 1)  # (n_dof, batch, n_t), a view
        carries = _carries_force(by_dof)
        self.loaded = np.flatnonzero(carries)
        self.batch = f.shape[0]
        self.basis = None
        self.modal_samples = None  # Phi^T f in time (m, batch, n_t), when formed
        if basis is not None and basis[0].shape[1] < self.loaded.size:
            # more loaded dofs than modes: transform the modal forces Phi^T f instead (every
            # projection the modes make lies in the span of Phi^T: P = (P M Phi) Phi^T)
            self.basis = basis[1]  # M Phi
            shapes = basis[0]
            by_dof = (shapes.T @ by_dof.reshape(by_dof.shape[0], -1)).reshape(
                (shapes.shape[1],) + by_dof.shape[1:]
            )
            self.modal_samples = by_dof  # kept for the peaks between samples (small)
        elif self.loaded.size < carries.size:
            by_dof = by_dof[self.loaded]
        # (loaded dofs or modes, batch, bins)
        self.force = scipy.fft.rfft(by_dof, axis=-1, workers=workers)
        self.force_mean = self.force[:, :, 0].real.copy()  # bin 0: the mean force (times N)
        # the force's spectra may be dropped once the last group of modes has its modal forces
        self.drop_force_after_second_order = False
        self.weights = grid.weights
        # with all dofs out, a comes from the physical equation of motion at the samples;
        # for a subset, from the modal one through the spectra (it needs no other dof)
        self.a_needed = not np.array_equal(out, np.arange(f.shape[1]))
        # output-dof spectra, accumulated: u and v stacked (2, n_out, batch, bins), so that
        # one product maps modes to both and one inverse transform returns both
        self.uv: Any = None
        self.a: Any = None
        self.extras: list[tuple] = []  # time-domain terms: (shapes_out, q, q_dot, q_ddot)
        # modal spectra mapped to the dofs after their inverse transform, when rows
        # outnumber modes: ("uv", rows, (2, m, batch, bins)) or ("u" | "v" | "a", rows,
        # (m, batch, bins))
        self.modal_terms: list[tuple] = []

    @property
    def held(self) -> bool:
        return self.interpolation != "trig"

    @property
    def tau(self):
        """Time since t0 at the samples."""
        return self.grid.tau

    def modal_force(self, projection, out=None):
        """Spectra of the modal forces ``projection @ f`` (projection: (m, n_dof)):
        (m, batch, bins), into `out` (C-contiguous) when given."""
        force = self.force.reshape(self.force.shape[0], self.batch * self.omega.size)
        rows = self._on_force_rows(projection)
        if out is None:
            modal = matmul_new(rows, force, complex)
        else:
            modal = gemm_into(out.reshape(rows.shape[0], -1), rows, force, beta=0.0)
        return modal.reshape(projection.shape[0], self.batch, self.omega.size)

    def value_at_t0(self, spectra):
        """(1/N) sum over all N bins: the value at t0 of the signal with these rfft spectra.

        spectra (m, batch, bins) -> (batch, m); (2, m, batch, bins) -> (batch, m, 2).
        """
        total = hermitian_sum(spectra, self.n).real
        return (total / self.n).T

    def complex_value_at_t0(self, spectra):
        """(1/N) sum_n w_n X_n over the rfft bins, complex: spectra (m, batch, bins) ->
        (batch, m). Its real part is `value_at_t0`; the complex sum is what a complex
        combination of these spectra (complex modes) needs before the real part is taken."""
        return (hermitian_sum(spectra, self.n) / self.n).T

    def mean_force(self, projection):
        """The mean over the record of the modal forces ``projection @ f``: (batch, m)."""
        return (self._on_force_rows(projection) @ self.force_mean).T / self.n

    def _on_force_rows(self, projection):
        """`projection` (k, n_dof) as it acts on the rows of `force` (loaded dofs or modes)."""
        if self.basis is not None:
            # a small product (k x n_dof x m), made on this thread: the BLAS library's threads
            # for it cost up to 100 ms each on a busy machine (measured)
            dtype = complex if np.iscomplexobj(projection) else float
            return matmul_new(projection, self.basis, dtype)
        return projection[:, self.loaded]

    def add_spectra(self, quantity, term):
        """Add output-dof spectra to "u" or "v" or "a" (n_out, batch, bins), or to "uv"
        (2, n_out, batch, bins); None adds nothing (a term kept for `finish`)."""
        if term is None:
            return
        if quantity == "a":
            if self.a is None:
                self.a = term
            else:
                self.a += term
            return
        if quantity == "uv" and self.uv is None:
            self.uv = term
            return
        if self.uv is None:
            self.uv = np.zeros((2, self.out.size, self.batch, self.omega.size), dtype=complex)
        target = self.uv if quantity == "uv" else self.uv["uv".index(quantity)]
        target += term

    def project_pair(self, rows, modal, coefficients, inverse):
        """`project` for u and v at once: modal (2, m, batch, bins) periodic spectra of the
        real normal modes and coefficients (2, batch, 2, m) (displacement, velocity) of the
        transient ``(c0 + c1 w_n) / den`` (`add_transients`, `inverse` = 1/den (m, bins)).
        The transients are added to `modal` (in the modal domain). Returns (2, n_out, batch,
        bins); or None when there are more output dofs than modes: then the modal spectra
        are kept for `finish`, which maps them to the dofs after their inverse transform
        (fewer rows to transform, the same real products)."""
        add_transients(modal[0], coefficients[0], inverse, self.back)
        add_transients(modal[1], coefficients[1], inverse, self.back)
        if rows.shape[0] > rows.shape[1]:
            self.modal_terms.append(("uv", rows, modal))
            return None
        return project_real(rows, modal)

    def project(self, rows, modal, quantity=None):
        """``rows @ modal``: rows (n_out, m) mode shapes at the output dofs, modal (m, batch,
        bins) spectra of each case; returns (n_out, batch, bins). Real `rows` (real normal
        modes): one real product on the real view of `modal`; with more output dofs than
        modes and the `quantity` ("u", "v" or "a") it is for, the modal spectra are kept for
        `finish` instead, as in `project_pair` (None returned). Complex `rows` (complex
        modes): one complex product.
        """
        m, batch, bins = modal.shape
        if not np.iscomplexobj(rows):
            if rows.shape[0] > m and quantity is not None:
                self.modal_terms.append((quantity, rows, modal))
                return None
            return project_real(rows, modal[None])[0]
        term = matmul_new(rows, modal.reshape(m, batch * bins), complex)
        return term.reshape(rows.shape[0], batch, bins)

    def exact_corrections(self, A, B, gamma0, gamma1, projection):
        """Spectra of (exact d_r - linear d_r) over the intervals that a breakpoint splits.

        The one-step input terms of a force linear from f_r to f_{r+1} are
        ``d_r = Gamma0 f_r + Gamma1 (f_{r+1} - f_r)``; an interval with breakpoints inside
        (or a jump at its end) gets its exact term, integrated piece by piece.
        Returns (m, s, bins) or None.
        """
        if self.exact_load is None:
            return None
        load, t = self.exact_load, self.t
        knots = load.breakpoints
        knots = knots[(knots > t[0]) & (knots <= t[-1])]
        interval = np.searchsorted(t, knots, side="right") - 1
        # a kink on a sample is already exact; a jump on a sample ends the interval before it
        on_sample = np.abs(knots - t[interval]) <= 1e-12 * self.dt
        jump = np.isin(knots, load.jumps)
        affected = np.unique(np.concatenate([interval[~on_sample], interval[on_sample & jump] - 1]))
        affected = affected[(affected >= 0) & (affected < t.size - 1)]
        if affected.size == 0:
            return None
        # the pieces of every affected interval at once: (start, end, interval) in time order
        inner = knots[~on_sample]
        points = np.concatenate(
            [t[affected], t[affected + 1], inner[np.isin(interval[~on_sample], affected)]]
        )
        owner = np.concatenate(
            [affected, affected, interval[~on_sample][np.isin(interval[~on_sample], affected)]]
        )
        order = np.lexsort((points, owner))
        points, owner = points[order], owner[order]
        same = owner[1:] == owner[:-1]  # consecutive points of one interval bound a piece
        starts, ends, piece_owner = points[:-1][same], points[1:][same], owner[:-1][same]
        column = np.searchsorted(affected, piece_owner)  # which affected interval
        first = np.ones(piece_owner.size, dtype=bool)
        first[1:] = piece_owner[1:] != piece_owner[:-1]
        rank = np.arange(piece_owner.size) - np.maximum.accumulate(
            np.where(first, np.arange(first.size), 0)
        )
        steps, index = group_steps(ends - starts)
        sub_phi, sub_g0, sub_g1 = foh_coefficients(A, B, steps, expm=expm_stack)
        fa = projection @ load.at(starts)  # (m, pieces)
        fb = projection @ load.left(ends)
        # state over each interval, piece by piece (as many passes as the most pieces in one)
        state = np.zeros((affected.size,) + gamma0.shape, dtype=complex)  # (intervals, m, s)
        for j in range(int(rank.max()) + 1):
            piece = np.flatnonzero(rank == j)
            k, col = index[piece], column[piece]
            state[col] = np.einsum("pmij,pmj->pmi", sub_phi[k], state[col])
            state[col] += sub_g0[k][..., 0] * fa[:, piece].T[..., None]
            state[col] += sub_g1[k][..., 0] * (fb - fa)[:, piece].T[..., None]
        f = self.f[0]  # an exact load is a single case
        fa, fb = projection @ f[:, affected], projection @ f[:, affected + 1]  # (m, intervals)
        linear = gamma0[None] * fa.T[..., None] + gamma1[None] * (fb - fa).T[..., None]
        # the spectrum of the corrections placed at their intervals: one FFT, O(N log N)
        sequence = np.zeros(gamma0.shape + (self.n,), dtype=complex)
        sequence[..., affected] = np.moveaxis(state - linear, 0, -1)
        return scipy.fft.fft(sequence, axis=-1, workers=self.workers)[..., : self.omega.size]

    def finish(self, system, n_out, into=None, a_into=None):
        """Inverse FFTs (eq. 36, 62) plus the time-domain terms; acceleration from the EOM.

        Returns u, v, a as (batch, n_out, n_t) arrays. u and v are written into `into`
        (2, n_out dofs, batch, n_t), a view of the caller's arrays, where they need nothing
        added after their inverse FFT (no time-domain terms, no padding, one FFT thread):
        then u and v are views of it, and no copy of them is made. An acceleration from the
        physical equation of motion is written into `a_into` (batch, n_out dofs, n_t) when
        it is given.
        """
        self.force = None  # the force's spectra are not needed any more
        shape = (self.out.size, self.batch, self.n)
        direct = (
            into is not None
            and self.uv is not None
            and not self.extras
            and not self.modal_terms
            and n_out == self.n
            and self.workers in (None, 1)
        )
        # the spectra are not needed after their transform: it may work in their memory
        if self.uv is None:
            uv = np.zeros((2,) + shape)
        elif direct:
            # numpy's FFT writes into a strided output (scipy's makes a new array)
            uv = np.fft.irfft(self.uv, n=self.n, axis=-1, out=into)
        else:
            uv = self._inverse(self.uv)
        self.uv = None
        u, v = uv
        a = None
        if self.a_needed:
            a = np.zeros(shape) if self.a is None else self._inverse(self.a)
            self.a = None
        while self.modal_terms:
            quantity, rows, modal = self.modal_terms.pop(0)
            series = self._inverse(modal)
            del modal
            if quantity == "uv":
                add_modes(u, rows, series[0])
                add_modes(v, rows, series[1])
            else:
                add_modes({"u": u, "v": v, "a": a}[quantity], rows, series)
            del series
        for rows, q, q_dot, q_ddot in self.extras:  # (r, batch, n_t) modal time series
            add_modes(u, rows, q)
            add_modes(v, rows, q_dot)
            if a is not None:
                add_modes(a, rows, q_ddot)
        u, v = u[..., :n_out], v[..., :n_out]
        u, v = np.moveaxis(u, 0, 1), np.moveaxis(v, 0, 1)
        if a is not None:
            return u, v, np.moveaxis(a[..., :n_out], 0, 1)
        # the equation of motion at the samples, in physical coordinates (all dofs here),
        # case by case: each case's force and state rows are contiguous (no strided copies)
        if self.batch == 1 and a_into is None:
            state = uv[:, :, 0].reshape(2 * shape[0], -1)
            return u, v, kernels.acceleration_from_state(system, self.f[0], state)[None, :, :n_out]
        a = np.empty((self.batch, shape[0], n_out)) if a_into is None else a_into
        for case in range(self.batch):
            state = uv[:, :, case].reshape(2 * shape[0], -1)
            a[case] = kernels.acceleration_from_state(system, self.f[case], state)[:, :n_out]
        return u, v, a

    def _inverse(self, spectra):
        """irfft over the last axis, in the spectra's memory where it can."""
        return scipy.fft.irfft(spectra, n=self.n, axis=-1, workers=self.workers, overwrite_x=True)


def _carries_force(by_dof):
    """Which rows of `by_dof` (n_dof, batch, n_t) are not all zero: a look at the first
    `FIRST_SAMPLES` samples of each row settles most of them (a record that starts with a
    force); only the others are read in full."""
    carries = np.any(by_dof[:, :, :FIRST_SAMPLES], axis=(1, 2))
    if not carries.all():
        rest = np.flatnonzero(~carries)
        carries[rest] = np.any(by_dof[rest], axis=(1, 2))
    return carries


def add_modes(out, rows, modal):
    """out (n_out, batch, n) += rows (n_out, r) @ modal (r, batch, n), in place."""
    r = modal.shape[0]
    gemm_into(out.reshape(out.shape[0], -1), rows, np.ascontiguousarray(modal).reshape(r, -1))


def add_transients(modal, coefficients, inverse, back):
    """modal (m, batch, bins) += ``(c0[b, k] + c1[b, k] w_n) inverse[k, n]`` for each mode
    k and case b, in place: the transient of the real normal modes over their common
    denominator (`inverse` = 1/den, `back` = w_n; coefficients (batch, 2, m) = c0, c1).

    For a batch of `BATCHED_TRANSIENTS` cases or more, each mode's cases are one product
    (batch, 2) @ (2, bins) with its two factors 1/den and w/den, accumulated into `modal`
    in one pass; for fewer, a block of modes at a time by elementwise passes (a bounded
    temporary), which is faster than a product with so few rows."""
    m, batch, bins = modal.shape
    if batch >= BATCHED_TRANSIENTS and modal.flags.c_contiguous:
        factors = np.empty((2, bins), dtype=complex)
        for k in range(m):
            factors[0] = inverse[k]
            np.multiply(inverse[k], back, out=factors[1])
            gemm_into(modal[k], np.ascontiguousarray(coefficients[:, :, k]), factors)
        return
    step = max(1, PROJECTION_BLOCK // (batch * bins))
    scratch = np.empty((min(step, m), batch, bins), dtype=complex)
    for start in range(0, m, step):
        modes = slice(start, min(start + step, m))
        temporary = scratch[: modes.stop - modes.start]
        np.multiply(coefficients[:, 1, modes].T[:, :, None], back, out=temporary)
        temporary += coefficients[:, 0, modes].T[:, :, None]
        temporary *= inverse[modes, None, :]
        modal[modes] += temporary


def project_real(rows, modal):
    """``rows @ modal[q]`` for q = 0 .. Q-1: real rows (n_out, m) on complex spectra
    (Q, m, batch, bins), each a real product on the interleaved real view (no complex
    product, no zero blocks), into a new array (Q, n_out, batch, bins). (A product in the
    modal spectra's own memory, block by block, measured 1.5 to 1.7 times slower.)"""
    count, m, batch, bins = modal.shape
    n_out = rows.shape[0]
    modal = np.ascontiguousarray(modal)  # (the reshape of a non-contiguous array is a copy)
    flat = modal.reshape(count, m, batch * bins).view(np.float64)  # (Q, m, 2 batch bins)
    term = np.empty((count, n_out, batch, bins), dtype=complex)
    for q in range(count):
        gemm_into(term[q].reshape(n_out, -1).view(np.float64), rows, flat[q], beta=0.0)
    return term
