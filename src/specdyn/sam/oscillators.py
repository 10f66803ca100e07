"""A bank of single-degree-of-freedom oscillators driven by one record, by one SAM solve.

Each oscillator ``u'' + c u' + omega^2 u = f(t)`` starts at rest; all of them share the
record's one transform. Their states at the samples are exact for the record's reading
(straight lines between samples, or held samples), as for any SAM solve: this is the part
of `specdyn.spectra` that is the SAM.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.fft
from numpy.typing import NDArray

from specdyn._blas import matmul_new
from specdyn._plans import BUDGET
from specdyn.sam.grid import Grid
from specdyn.sam.modes import SecondOrderModes
from specdyn.sam.plans import hold_polynomial, second_order_plan
from specdyn.sam.second_order import add_second_order, transient_numerators
from specdyn.sam.spectrum import Spectrum, add_modes, add_transients


@dataclass(frozen=True)
class OscillatorStates:
    """The states at the samples of some of the oscillators.

    Attributes
    ----------
    index : ndarray (k,)
        Which oscillators (positions in the arrays given to `oscillator_states`), in order.
    u, v : ndarrays (k, n_t)
        Displacements and velocities at the samples.
    omega, c : ndarrays (k,)
        The oscillators.
    force : ndarray (n_t,)
        The force at the samples.
    ramp : bool
        Whether the force is read as straight lines between samples (else held).
    dt : float
        The step.
    """

    index: NDArray[np.intp]
    u: NDArray[np.float64]
    v: NDArray[np.float64]
    omega: NDArray[np.float64]
    c: NDArray[np.float64]
    force: NDArray[np.float64]
    ramp: bool
    dt: float


def oscillator_states(record, dt, omega, c, interpolation, block_bytes=2**21):
    """The states at the samples of every oscillator ``u'' + c u' + omega^2 u = record``,
    from rest, by one SAM solve.

    Parameters
    ----------
    record : ndarray (n_t,)
        The force at the samples (the same on every oscillator).
    dt : float
        The step.
    omega, c : ndarrays (m,)
        Natural frequencies (> 0) and damping coefficients (>= 0).
    interpolation : {"foh", "zoh"}
        The reading of the record.
    block_bytes : int
        The regular oscillators come a block at a time, with u and v of about this many
        bytes (so that the next step finds them in the processor's cache).

    Yields
    ------
    OscillatorStates
        Blocks of the regular oscillators, then (if any) those that resonate with a bin or
        are slow for the record, which take the SAM's general path; `index` says which are
        which (in the order given).

    Notes
    -----
    The record is padded to N >= n_t + 1 samples (held after its end: later samples do not
    change earlier ones). Each oscillator's periodic state spectra are those of the hold
    (`specdyn.sam.second_order`): ``X_n = (a0 + a1 w_n + a2 w_n^2) P_n / den_n`` with
    w_n = exp(-i w_n dt), and its transient (eq. 45-46 over the same denominator) is
    ``(A - B w_n) / den_n``, A and B from the state at t0 that it must cancel (from rest:
    minus the periodic state there, eq. 57). So the numerators of all oscillators are one
    matrix product of their five coefficients with the shared rows P, w P, w^2 P, 1, w; one
    multiplication by the kept 1/den and one inverse transform give u and v.
    """
    n = record.size
    ramp = interpolation == "foh"
    if not np.any(record):  # from rest and no force: at rest
        zeros = np.zeros((omega.size, n))
        yield OscillatorStates(np.arange(omega.size), zeros, zeros, omega, c, record, ramp, dt)
        return
    size = scipy.fft.next_fast_len(n + 1, real=True)
    padded = np.empty(size)
    padded[:n] = record
    padded[n:] = record[-1]
    grid, parts = _oscillator_plans(omega, c, size, dt, interpolation)
    for index, modes, plan, general in parts:
        if general:
            u, v = _general_states(grid, padded, modes, plan, interpolation)
            yield OscillatorStates(
                index, u[:, :n], v[:, :n], omega[index], c[index], record, ramp, dt
            )
            continue
        bank = _Bank(grid, padded, modes, plan)
        rows = max(1, block_bytes // (16 * size))
        for start in range(0, index.size, rows):
            block = slice(start, min(start + rows, index.size))
            u, v = bank.states(block)
            k = index[block]
            yield OscillatorStates(k, u[:, :n], v[:, :n], omega[k], c[k], record, ramp, dt)


class _Bank:
    """The SAM's states of oscillators with no resonant pair and no slow mode, a block of
    them at a time (`states`), from what all of them share: the record's spectrum and the
    rows P, w P, w^2 P, 1, w of their numerators."""

    def __init__(self, grid, padded, modes, plan) -> None:
        self.grid, self.modes, self.plan = grid, modes, plan
        force = scipy.fft.rfft(padded)
        basis = np.empty((5, grid.n_bins), dtype=complex)  # P, w P, w^2 P, 1, w
        basis[0] = force
        np.multiply(force, grid.back, out=basis[1])
        np.multiply(basis[1], grid.back, out=basis[2])
        basis[3], basis[4] = 1.0, grid.back
        self.basis = basis
        # for the real parts of the sums over all N bins: Re(sum_n x_n b_n) is one real
        # product of x's interleaved (re, im) pairs with the rows (Re b_n, -Im b_n)
        weighted = basis[:3] * grid.weights
        self.weighted = np.empty((2 * grid.n_bins, 3))
        self.weighted[0::2], self.weighted[1::2] = weighted.real.T, -weighted.imag.T

    def states(self, block: slice):
        """u, v (rows, N) of the oscillators `block`."""
        grid, plan = self.grid, self.plan
        size, dt = grid.n, grid.dt
        # the polynomial's coefficients (m, 2) for u and v, from the hold's one-step terms
        a0, a1, a2 = hold_polynomial(plan.gamma0[block], plan.gamma1[block], plan.adjugate[block])
        inverse = plan.factors[block]  # 1/den (rows, bins)
        # Eq. (57): the periodic state at t0, (1/N) sum over all bins (the rfft weights)
        rows = inverse.shape[0]
        sums = matmul_new(inverse.view(float), self.weighted, float) / size  # (rows, 3)
        start = a0 * sums[:, :1] + a1 * sums[:, 1:2] + a2 * sums[:, 2:3]  # (rows, 2)
        numerators = transient_numerators(
            self.modes.omega[block],
            self.modes.c[block],
            plan.lam1[block],
            plan.lam2[block],
            tuple(entry[block] for entry in plan.phi),
            -start[None, :, 0],
            -start[None, :, 1],
            dt,
            size,
            plan.time_domain[block],
        )
        # real: each pair of characteristic values is real or conjugate, and so are its
        # constants (eq. 58-60), so that A = 2 Re(a1 c1) and B = 2 Re(a1 c1 mu2) (their
        # imaginary parts are round-off); real coefficients make the product below a real one
        num_a, num_b, num_a_dot, num_b_dot = (x[0].real for x in numerators)
        coefficients = np.empty((2, rows, 5))  # u, then v
        for q, (num, num_b_q) in enumerate(((num_a, num_b), (num_a_dot, num_b_dot))):
            coefficients[q, :, 0], coefficients[q, :, 1] = a0[:, q], a1[:, q]
            coefficients[q, :, 2], coefficients[q, :, 3] = a2[:, q], num
            coefficients[q, :, 4] = -num_b_q
        # the numerators (2, rows, bins)
        spectra = matmul_new(coefficients.reshape(2 * rows, 5), self.basis, complex)
        spectra = spectra.reshape(2, rows, -1)
        spectra *= inverse
        u, v = scipy.fft.irfft(spectra, n=size, axis=-1, overwrite_x=True)
        return u, v


def _oscillator_plans(omega, c, size, dt, interpolation):
    """The grid and the SAM plans of a set of oscillators on it: a list of (index, modes,
    plan, general) for the regular oscillators and (if any) those that resonate with a bin
    or are slow for the record (`general`: the SAM's general path). Kept like any SAM
    plan: the next record of the same length (a suite of records) only reads them."""
    reading = "holds" if interpolation == "foh" else interpolation
    owner = ("oscillators", omega.tobytes(), c.tobytes())

    def build():
        grid = Grid.build(size, dt)

        def plan_of(index):
            modes = SecondOrderModes(np.eye(index.size), omega[index], c[index])
            return modes, second_order_plan(modes, grid, reading)

        everyone = np.arange(omega.size)
        modes, plan = plan_of(everyone)
        special = plan.time_domain.copy()
        if plan.on_circle is not None:
            special |= plan.on_circle.any(axis=1)
        if not special.any():
            return grid, [(everyone, modes, plan, False)]
        parts = [(np.flatnonzero(special), True)]
        if not special.all():
            parts.insert(0, (np.flatnonzero(~special), False))
        return grid, [(index, *plan_of(index), general) for index, general in parts]

    return BUDGET.shared.get((owner, size, dt, reading), build)


class _BankSpectrum(Spectrum):
    """The SAM's per-load work for m uncoupled oscillators driven by one record: the modal
    forces are the record's one spectrum, and each oscillator is its own output (no
    products with mode shapes)."""

    def _on_force_rows(self, projection):
        return projection.sum(axis=1, keepdims=True)  # every oscillator sees the same force

    def project_pair(self, rows, modal, coefficients, inverse):
        for q in range(2):  # in place: the periodic spectra are not needed afterwards
            add_transients(modal[q], coefficients[q], inverse, self.back)
        return modal

    def finish_states(self):
        u, v = scipy.fft.irfft(self.uv, n=self.n, axis=-1, workers=self.workers, overwrite_x=True)
        for rows, q, q_dot, _ in self.extras:  # rows: columns of the identity
            add_modes(u, rows, q)
            add_modes(v, rows, q_dot)
        return u[:, 0], v[:, 0]


def _general_states(grid, padded, modes, plan, interpolation):
    """u, v (m, N) by the SAM's general path for real modes (resonant pairs in the time
    domain, slow modes)."""
    m = modes.omega.size
    spectrum = _BankSpectrum(
        grid, grid.tau, padded[None, None, :], interpolation, None, np.arange(m), None
    )
    spectrum.a_needed = False
    zeros = np.zeros((1, m))
    add_second_order(spectrum, modes, plan, zeros, zeros)
    return spectrum.finish_states()
