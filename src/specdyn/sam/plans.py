"""Plans: what a SAM solve needs that depends on the system and the grid only.

Like an FFT plan, a plan is built once and then only read: the per-mode, per-bin factors
of the real normal modes (`SecondOrderPlan`) and of the complex modes (`FirstOrderPlan`) on
one grid and for one reading of the force. Plans are frozen (their arrays read-only) and
never refer back to the System. They are kept in the System's own plan store
(`specdyn._plans`), keyed by (N, dt, interpolation), bounded in bytes across models, and
released by `System.forget()` or when the System goes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import cast

import numpy as np
from numpy.typing import NDArray

from specdyn._exact import expm_stack, foh_coefficients, oscillator_holds
from specdyn.modal_analysis import characteristic_values
from specdyn.sam.formulas import (
    free_response_matrix,
    geometric_dft,
    second_order_matrices,
    unit_circle_factor,
)
from specdyn.sam.grid import Grid
from specdyn.sam.modes import FirstOrderModes, SecondOrderModes
from specdyn.sam.resonant import ResonantPairs, resonant_pairs

#: A mode with a characteristic value |lam| T below this is slow for the record: its
#: response to the mean force and its transient are taken in the time domain (as for a
#: rigid mode), where the DFT-domain split into periodic part and transient would cancel.
SLOW_MODE = 1.0
#: Modes whose two characteristic values are closer than this (relative to omega) use the
#: 2x2 matrix form of the transient instead of the paper's eigen-form (near-critical damping).
SEPARATION = 0.1
#: A (mode, bin) pair resonates when |1 - mu w_n| < max(UNIT_CIRCLE_GUARD, RESONANT_BIN / N):
#: there the split into a periodic part and a transient would cancel digits (or not exist),
#: and that harmonic is solved in the time domain.
UNIT_CIRCLE_GUARD = 1e-6
RESONANT_BIN = 1.0


def resonance_guard(n: int) -> float:
    return max(UNIT_CIRCLE_GUARD, RESONANT_BIN / n)


def _freeze(plan):
    for item in fields(plan):
        value = getattr(plan, item.name)
        if isinstance(value, np.ndarray):
            value.setflags(write=False)
    return plan


def one_step(A, B, dt, interpolation):
    """Phi, Gamma0, Gamma1 of one step for a batch of modes (A (m, s, s), B (m, s, 1));
    Gamma1 = 0 for a zero-order hold."""
    phi, gamma0, gamma1 = (x[0] for x in foh_coefficients(A, B, np.array([dt])))
    gamma0, gamma1 = gamma0[..., 0], gamma1[..., 0]
    if interpolation == "zoh":
        gamma1 = np.zeros_like(gamma1)
    return phi, gamma0, gamma1


# ---------------------------------------------------------------------------------------
# Real normal modes
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class SecondOrderPlan:
    """The factors of the real normal modes q'' + c q' + omega^2 q = p on one grid.

    Attributes
    ----------
    lam1, lam2 : (m,) characteristic values (eq. 42).
    phi : the four entries of Phi = exp(A dt), each (m,).
    factors : (m, bins) 1/den of the transient, den = (1 - mu1 w)(1 - mu2 w); 0 at the
        resonant pairs (its other factor, w/den, is this times the grid's `back`, made where
        it is used: one array of n_t complex values per mode less to keep and to read).
    on_circle : (m, bins) bool or None: the resonant pairs.
    time_domain : (m,) bool: rigid and slow modes (mean force and transient in time).
    slow_gamma0 : (m, 2): the state a unit constant force drives over one step (for the
        mean force of the time-domain modes).
    compliance : (m, bins) 1/D(w_n) (trig), or None.
    multipliers : (2, m, bins) the hold's periodic factors (zoh, foh, exact), or None.
    A, B, gamma0, gamma1, adjugate : the hold's one-step matrices (holds), or None.
    resonant : ResonantPairs or None: what the resonant pairs need, made once
        (`specdyn.sam.resonant`).
    """

    lam1: NDArray[np.complex128]
    lam2: NDArray[np.complex128]
    phi: tuple
    factors: NDArray[np.complex128]
    on_circle: NDArray[np.bool_] | None
    time_domain: NDArray[np.bool_]
    slow_gamma0: NDArray[np.float64]
    compliance: NDArray[np.complex128] | None = None
    multipliers: NDArray[np.complex128] | None = None
    A: NDArray[np.float64] | None = None
    B: NDArray[np.float64] | None = None
    gamma0: NDArray[np.float64] | None = None
    gamma1: NDArray[np.float64] | None = None
    adjugate: NDArray[np.float64] | None = None
    resonant: ResonantPairs | None = None


def second_order_plan(modes: SecondOrderModes, grid: Grid, interpolation: str):
    """The per-mode, per-bin factors of the real normal modes on a grid: characteristic
    values, Phi over one step, 1/den and w/den of the transient, and the periodic part's
    1/D(w_n) (trig) or hold multipliers (zoh, foh, exact); the modes solved in the time
    domain (rigid, and slow for this record: |lam| T < SLOW_MODE) and the resonant
    (mode, bin) pairs, whose periodic part is taken in the time domain (zero here)."""
    omega_k, c = modes.omega, modes.c
    m = omega_k.size
    w, dt = grid.omega, grid.dt
    lam1, lam2 = characteristic_values(omega_k, c)
    slow = modes.rigid | (np.minimum(np.abs(lam1), np.abs(lam2)) * grid.n * dt < SLOW_MODE)
    phi = tuple(free_response_matrix(omega_k, c, dt))
    p11, p12, p21, p22 = phi
    for entry in phi:
        entry.setflags(write=False)
    factors = np.empty((m, w.size), dtype=complex)
    on_circle = _inverse_denominator(p11 + p22, np.exp(-c * dt), lam1, lam2, grid, slow, factors)
    A, B = second_order_matrices(omega_k, c)
    # closed forms, no matrix exponential (trig needs them for the slow modes only)
    held = slice(None) if interpolation != "trig" else slow
    if interpolation != "trig":  # every mode: from the Phi just made
        gamma0, gamma1 = oscillator_holds(omega_k, c, dt, phi=(p12, p22))
    elif slow.any():
        gamma0, gamma1 = oscillator_holds(omega_k[held], c[held], dt)
    else:  # (no call on empty arrays)
        gamma0 = gamma1 = np.zeros((0, 2))
    slow_gamma0 = gamma0[slow[held]]
    common = dict(
        lam1=lam1,
        lam2=lam2,
        phi=phi,
        factors=factors,
        on_circle=on_circle,
        time_domain=slow,
        slow_gamma0=slow_gamma0,
    )
    if interpolation == "trig":
        dynamic_stiffness = np.empty((m, w.size), dtype=complex)
        np.subtract(omega_k[:, None] ** 2, w**2, out=dynamic_stiffness.real)
        np.multiply(c[:, None], w, out=dynamic_stiffness.imag)
        dynamic_stiffness[slow, 0] = 1.0  # the mean force on a slow mode: time domain
        if on_circle is not None:
            dynamic_stiffness[on_circle] = 1.0
        compliance = np.divide(1.0, dynamic_stiffness, out=dynamic_stiffness)  # 1/D
        resonant = None
        if on_circle is not None:
            compliance[on_circle] = 0.0  # resonant pairs: time domain
            gains = _harmonic_gains(A, B, on_circle, w, dt)
            resonant = resonant_pairs(on_circle, phi, omega_k, c, grid, gains)
        return _freeze(SecondOrderPlan(**common, compliance=compliance, resonant=resonant))
    if interpolation == "zoh":
        gamma1 = np.zeros_like(gamma1)
    adjugate = np.empty((m, 2, 2))  # adj(Phi) = [[p22, -p12], [-p21, p11]]
    adjugate[:, 0, 0], adjugate[:, 0, 1] = p22, -p12
    adjugate[:, 1, 0], adjugate[:, 1, 1] = -p21, p11
    a0, a1, a2 = hold_polynomial(gamma0, gamma1, adjugate)
    multipliers = np.empty((2, m, w.size), dtype=complex)
    a0, a1, a2 = (np.ascontiguousarray(x.T)[:, :, None] for x in (a0, a1, a2))  # (2, m, 1)
    for rows in _row_blocks(m, 2 * w.size):
        # (a0 + a1 w + a2 w^2) / den, with w = cos - i sin; 0 at the resonant pairs (the
        # sums in contiguous arrays, written once into the complex one's parts)
        polynomial = multipliers[:, rows]
        part = np.multiply(a1[:, rows], grid.cos1)
        scratch = np.multiply(a2[:, rows], grid.cos2)
        part += scratch
        np.add(part, a0[:, rows], out=polynomial.real)
        np.multiply(a1[:, rows], grid.sin1, out=part)
        np.multiply(a2[:, rows], grid.sin2, out=scratch)
        part += scratch
        np.negative(part, out=polynomial.imag)
        polynomial *= factors[rows]
    resonant = None
    if on_circle is not None:
        # the hold's drive of a harmonic z^r over a step: (Gamma0 - Gamma1 + Gamma1 / w_n) p
        k, bins = np.nonzero(on_circle)
        hold = (gamma0 - gamma1)[k] + gamma1[k] / grid.back[bins, None]
        resonant = resonant_pairs(on_circle, phi, omega_k, c, grid, hold)
    plan = SecondOrderPlan(
        **common,
        resonant=resonant,
        multipliers=multipliers,
        A=A,
        B=B,
        gamma0=gamma0,
        gamma1=gamma1,
        adjugate=adjugate,
    )
    return _freeze(plan)


def hold_polynomial(gamma0, gamma1, adjugate):
    """a0, a1, a2 (each (m, 2)) of a hold's periodic state spectra
    ``X_n = (a0 + a1 w_n + a2 w_n^2) p_n / den_n`` (see `second_order._held_periodic`):
    with g = Gamma0 - Gamma1 and h = Gamma1, a0 = h, a1 = g - adj(Phi) h, a2 = -adj(Phi) g."""
    g, h = gamma0 - gamma1, gamma1
    return h, g - np.einsum("mij,mj->mi", adjugate, h), -np.einsum("mij,mj->mi", adjugate, g)


def _harmonic_gains(A, B, on_circle, w, dt):
    """For each resonant (mode, bin) pair of the trigonometric reading: the 2-vector
    ``int_0^dt exp(A (dt - s)) B exp(i w_n s) ds``, the state that the harmonic
    exp(i w_n t) drives over one step (Van Loan's augmented exponential)."""
    modes, bins = np.nonzero(on_circle)
    augmented = np.zeros((modes.size, 3, 3), dtype=complex)
    augmented[:, :2, :2] = A[modes] * dt
    augmented[:, :2, 2:] = B[modes] * dt
    augmented[:, 2, 2] = 1j * w[bins] * dt
    return expm_stack(augmented)[:, :2, 2]


def _inverse_denominator(trace, det, lam1, lam2, grid, skip, out):
    """1 / ((1 - mu1 w_n)(1 - mu2 w_n)) per mode and bin into `out`, and the resonant
    (mode, bin) pairs: where a factor is small (a lightly or un-damped characteristic value
    on or next to a bin, or aliased onto one), below `resonance_guard`.

    The quadratic form ``1 - tr w + det w^2`` (real coefficients, so real arithmetic) is
    cheap; where a factor is small it loses digits, and there the denominator is rebuilt
    from the factors in expm1 form. At a resonant pair the common-denominator form of the
    transient is 0/0, and the split into a periodic part and a transient cancels digits:
    those pairs get 0 here; their transient takes a division-free form and their periodic
    part is replaced by the exact response to that bin's harmonic in the time domain.
    `skip` marks the modes whose bin 0 is handled in the time domain (rigid, slow).
    """
    w, dt = grid.omega, grid.dt
    with np.errstate(divide="ignore", invalid="ignore"):  # 0/0 only where fixed below
        for rows in _row_blocks(trace.size, w.size):
            tr, de = trace[rows, None], det[rows, None]
            real = np.multiply(tr, grid.cos1)
            np.subtract(1.0, real, out=real)
            scratch = np.multiply(de, grid.cos2)
            real += scratch
            imag = np.multiply(de, grid.sin2)  # minus the imaginary part of den
            np.multiply(tr, grid.sin1, out=scratch)
            imag -= scratch
            np.multiply(real, real, out=scratch)
            size = np.multiply(imag, imag)
            size += scratch
            np.divide(real, size, out=out.real[rows])  # conj(den) / |den|^2
            np.divide(imag, size, out=out.imag[rows])
    guard = resonance_guard(grid.n)
    k, bins, f1, f2 = bins_near(lam1, lam2, w, dt, max(1e-3, 2 * guard))
    keep = ~(skip[k] & (bins == 0))
    k, bins, f1, f2 = k[keep], bins[keep], f1[keep], f2[keep]
    vanishing = np.minimum(np.abs(f1), np.abs(f2)) < guard
    with np.errstate(divide="ignore", invalid="ignore"):
        out[k, bins] = np.where(vanishing, 0.0, 1.0 / (f1 * f2))
    out[skip, 0] = 1.0
    if not vanishing.any():
        return None
    on_circle = np.zeros((trace.size, w.size), dtype=bool)
    on_circle[k[vanishing], bins[vanishing]] = True
    return on_circle


def _row_blocks(rows: int, columns: int, size: int = 2**15):
    """Slices of at most about `size` / `columns` rows (at least one): the temporaries of a
    (rows, columns) computation made a block at a time stay in the processor's cache and
    are not fresh pages each time (measured 1.5 against 6 ms for 100 modes on 2049 bins)."""
    step = max(1, size // max(columns, 1))
    return [slice(start, min(start + step, rows)) for start in range(0, rows, step)]


def bins_near(lam1, lam2, w, dt, radius):
    """The (mode, bin) pairs where ``|1 - exp((lam - i w_n) dt)| < radius`` for lam = lam1
    or lam2 of the mode, and those two factors there: (modes, bins, f1, f2), flat arrays.

    Found without scanning all bins: only a characteristic value within `radius` of the
    unit circle can come close, and then only at the bins whose angle w_n dt is within
    about `radius` of its own. lam1 and lam2 of a mode are a conjugate pair or both real,
    so one window of bins around |Im lam| dt serves both."""
    n_bins = w.size
    step = float(w[1] * dt) if n_bins > 1 else math.pi  # 2 pi / N
    half = math.ceil(2 * radius / step) + 2
    close1, close2 = np.abs(lam1.real) * dt < radius, np.abs(lam2.real) * dt < radius
    k = np.nonzero(close1 | close2)[0]
    angle = (lam1.imag[k] * dt + math.pi) % (2 * math.pi) - math.pi  # in (-pi, pi]
    bins = (np.abs(angle) / step).astype(np.intp)[:, None] + np.arange(-half, half + 1)
    inside = (bins >= 0) & (bins < n_bins)
    bins[~inside] = 0
    # both factors on the windows (2, modes, window) in one go
    factors = unit_circle_factor(np.stack([lam1[k], lam2[k]])[:, :, None], w[bins], dt)
    close = np.stack([close1[k], close2[k]])[:, :, None] & (np.abs(factors) < radius)
    near = inside & (close[0] | close[1])
    rows = np.nonzero(near)[0]
    return k[rows], bins[near], factors[0][near], factors[1][near]


# ---------------------------------------------------------------------------------------
# Complex modes
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class FirstOrderPlan:
    """The factors of the complex modes y' = lam y + g f on one grid.

    Attributes
    ----------
    slow : (2e,) bool: zero and slow characteristic values (mean drive and transient in time).
    resonant : (2e, bins) bool: the resonant pairs (that harmonic in time).
    periodic : (2e, bins) the periodic part per unit drive (trig: 1/(i w - lam), the
        Nyquist term a cosine; holds: the hold's factor times w / (1 - mu w)); 0 where the
        time domain takes over.
    hold : (2e, bins) the hold's factor g + h z_n, or None (trig).
    transient : (2e, bins) the DFT of the sampled exponential exp(lam t) (eq. 46).
    A, B, gamma0, gamma1 : one-step matrices (holds), or None.
    """

    slow: NDArray[np.bool_]
    resonant: NDArray[np.bool_]
    periodic: NDArray[np.complex128]
    hold: NDArray[np.complex128] | None
    transient: NDArray[np.complex128]
    A: NDArray[np.complex128] | None = None
    B: NDArray[np.float64] | None = None
    gamma0: NDArray[np.complex128] | None = None
    gamma1: NDArray[np.complex128] | None = None


def first_order_plan(modes: FirstOrderModes, grid: Grid, interpolation: str):
    w, back, dt, n = grid.omega, grid.back, grid.dt, grid.n
    lam = modes.lam
    slow = np.abs(lam) * n * dt < SLOW_MODE
    factor = unit_circle_factor(lam, w, dt)
    resonant = np.abs(factor) < resonance_guard(n)
    resonant[slow, 0] = False
    transient = geometric_dft(lam, w, dt, n)
    if interpolation == "trig":
        denominator = 1j * w[None, :] - lam[:, None]
        denominator[slow, 0] = np.inf
        denominator[resonant] = np.inf
        # (numpy's stubs type 1 / complex array as float64)
        periodic = cast(NDArray[np.complex128], 1.0 / denominator)
        if n % 2 == 0:
            # the Nyquist term is a cosine: half at +w and half at -w
            nyquist = w[-1]
            half = 0.5 * (1 / (1j * nyquist - lam) + 1 / (-1j * nyquist - lam))
            half[resonant[:, -1]] = 0.0
            periodic[:, -1] = half
        return _freeze(FirstOrderPlan(slow, resonant, periodic, None, transient))
    A = lam[:, None, None]
    B = np.ones((lam.size, 1, 1))
    _, gamma0, gamma1 = one_step(A, B, dt, interpolation)
    # d_r = (g + h z_n) y-input, and (z - mu)^-1 = w / (1 - mu w)
    hold = gamma0 - gamma1 + gamma1 / back[None, :]  # (2e, bins)
    factor[slow, 0] = np.inf
    factor[resonant] = np.inf
    periodic = back / factor
    return _freeze(FirstOrderPlan(slow, resonant, periodic, hold, transient, A, B, gamma0, gamma1))
