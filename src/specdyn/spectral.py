"""The FFT-based spectral analysis method (SAM) of Lee, Kim & Cho (2005), and beyond it.

The paper's equations come first, in the paper's order, with its numbers in the comments.
The DFT convention is the paper's eq. (3)-(4) (numpy's): ``X_n = sum_r x_r exp(-i w_n t_r)``.

What the result is. The force between samples is read in one of these ways:

- ``"trig"`` (the paper's): the samples' real trigonometric interpolant (the Nyquist term
  of an even N a cosine), periodic with T = N dt;
- ``"zoh"`` / ``"foh"``: held constant / straight lines between samples (``scipy.signal.lsim``);
- ``"exact"``: a `PiecewiseLinear` force itself, breakpoints and jumps anywhere.

The response is split into a periodic part, computed bin by bin in the DFT domain, and a
homogeneous part (the transient) that makes the sum meet the initial conditions. For
``"trig"`` the periodic part is the continuous steady state ``D(w_n)^-1 F_n``; for the holds
it is the periodic solution of the exact one-step recurrence ``x_{r+1} = Phi x_r + d_r``,
whose transfer function ``(z_n - Phi)^-1`` is evaluated on the unit circle. Either way the
sum is the *exact* solution of the initial-value problem for that reading of the force, at
every sample: no wrap-around error, and the transient need not decay within T.

Modes. A classically damped system is solved in its real normal modes (pairs of
characteristic values per mode, any damping: under-, critically, over-damped, undamped,
rigid); any other viscous damping in the complex modes of the first-order form. Rigid-body
modes and modes whose characteristic values sit on the unit circle are handled in the time
domain where the DFT-domain formulas would divide by zero.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import scipy.fft
import scipy.linalg
from numpy.typing import NDArray

from specdyn import _validation as check
from specdyn._blas import gemm_into, matmul_new, one_blas_thread
from specdyn._exact import expm_stack, foh_coefficients, group_steps, phi1
from specdyn.loads import PiecewiseLinear
from specdyn.response import Response
from specdyn.system import System, characteristic_values

INTERPOLATIONS = ("trig", "zoh", "foh", "exact")
#: Modes whose two characteristic values are closer than this (relative to omega) use the
#: 2x2 matrix form of the transient instead of the paper's eigen-form (near-critical damping).
SEPARATION = 0.1
#: `pad` may be at most this many times the number of samples.
MAX_PAD_FACTOR = 4
#: A batch of load cases is solved in chunks whose spectra take about this many bytes.
CHUNK_BYTES = 2**22
#: The eigenvector matrix of the first-order form may have at most this condition number.
MAX_EIGENVECTOR_CONDITION = 1e8
#: A mode with a characteristic value |lam| T below this is slow for the record: its
#: response to the mean force and its transient are taken in the time domain (as for a
#: rigid mode), where the DFT-domain split into periodic part and transient would cancel.
SLOW_MODE = 1.0


# ---------------------------------------------------------------------------------------
# The paper's formulas
# ---------------------------------------------------------------------------------------


def bin_frequencies(n_samples: int, dt: float) -> NDArray[np.float64]:
    """Signed DFT frequencies w_n = 2 pi n / T of the `rfft` bins n = 0 .. N//2 (rad/s)."""
    return 2 * np.pi * scipy.fft.rfftfreq(n_samples, dt)


def hermitian_weights(n_samples: int) -> NDArray[np.float64]:
    """Weights w_n such that ``sum over all N bins of X_n = Re(sum_n w_n X_n)`` for rfft bins.

    Bins 0 and (even N) N/2 stand for themselves, every other rfft bin for itself and its
    conjugate N - n. Taking the real part of the Nyquist bin is what makes its term a cosine.
    """
    weights = np.full(n_samples // 2 + 1, 2.0)
    weights[0] = 1.0
    if n_samples % 2 == 0:
        weights[-1] = 1.0
    return weights


def geometric_dft(
    lam: NDArray[np.complex128], omega: NDArray[np.float64], dt: float, n_samples: int
) -> NDArray[np.complex128]:
    """Eq. (20)/(46): the DFT of the sampled exponential exp(lam t_r), r = 0 .. N-1.

    ``X_n = sum_r exp(alpha_n r) = (1 - exp(alpha_n N)) / (1 - exp(alpha_n))`` with
    ``alpha_n = (lam - i w_n) dt``. Evaluated as ``expm1(N alpha) / expm1(alpha)`` with
    alpha reduced to |Im alpha| <= pi, so that it keeps its digits, and equals N, when
    alpha is near 0 mod 2 pi i (an undamped mode on or aliased onto a DFT bin).

    Parameters
    ----------
    lam : complex array (m,)
        Characteristic values.
    omega : array (n_bins,)
        Bin frequencies w_n (rad/s), any sign.

    Returns
    -------
    complex array (m, n_bins)
    """
    alpha = _reduced_exponent(np.asarray(lam), np.asarray(omega), dt)
    numerator = np.expm1(n_samples * alpha)
    denominator = np.expm1(alpha)
    tiny = np.abs(alpha) < 1e-300
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = numerator / np.where(tiny, 1.0, denominator)
    return np.where(tiny, n_samples, ratio)


def transient_constants(
    lam1: NDArray[np.complex128],
    lam2: NDArray[np.complex128],
    d: NDArray[np.complex128],
    v: NDArray[np.complex128],
    x_bar: float,
) -> tuple[NDArray[np.complex128], NDArray[np.complex128]]:
    """Eq. (23)-(26)/(56)-(60): the constants a_1, a_2 of ``a_1 e^{lam1 t} + a_2 e^{lam2 t}``.

    Solves ``Xbar (a1 + a2) = d`` and ``Xbar (lam1 a1 + lam2 a2) = v``, where `d` and `v`
    are the paper's eq. (57c, d) (N times the modal initial values still to be met by the
    transient) and ``Xbar = sum_n X_kn = N`` exactly. For an under-damped mode
    (lam2 = conj(lam1)) this is the paper's eq. (58):
    ``a = (i/2) R (conj(lam) d - v)`` with ``R = 1 / (Im(lam) Xbar)`` (eq. 60), and a2 = conj(a1).
    Over-damped modes (two real values) use the same two equations.
    """
    a1 = (v - lam2 * d) / ((lam1 - lam2) * x_bar)
    a2 = (lam1 * d - v) / ((lam1 - lam2) * x_bar)
    return a1, a2


# ---------------------------------------------------------------------------------------
# Stable functions of a mode
# ---------------------------------------------------------------------------------------


def free_response_matrix(omega, c, tau):
    """exp(A tau) for ``A = [[0, 1], [-omega^2, -c]]``, as its four entries.

    ``exp(A tau) = e^{-c tau/2} [cosh(delta tau) I + (A + c/2 I) sinh(delta tau)/delta]`` with
    ``delta = sqrt(c^2/4 - omega^2)``: no division by delta (critical damping, rigid modes
    are exact), and exponentials of the characteristic values themselves where delta tau is
    large (no overflow for heavy over-damping).
    """
    omega, c, tau = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (omega, c, tau)))
    mean = -0.5 * c
    delta = np.sqrt((mean**2 - omega**2).astype(complex))
    x = delta * tau
    large = x.real > 20
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        growth = np.exp(mean * tau)
        cosh = growth * np.cosh(np.where(large, 0, x))
        sinhc = (
            growth * tau * np.where(np.abs(x) < 1e-300, 1.0, np.sinh(x) / np.where(x == 0, 1, x))
        )
        fast, slow = np.exp((mean + delta) * tau), np.exp((mean - delta) * tau)
        cosh = np.where(large, 0.5 * (fast + slow), cosh)
        sinhc = np.where(large, (fast - slow) / (2 * np.where(large, delta, 1)), sinhc)
    cosh, sinhc = cosh.real, sinhc.real
    return (cosh - mean * sinhc, sinhc, -(omega**2) * sinhc, cosh + mean * sinhc)


# ---------------------------------------------------------------------------------------
# The modal forms of a system
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _SecondOrderModes:
    """Real normal modes q'' + c q' + omega^2 q = phi^T f (classical damping or rigid modes)."""

    shapes: NDArray[np.float64]  # (n_dof, m), mass-normalised
    omega: NDArray[np.float64]
    c: NDArray[np.float64]

    @property
    def rigid(self):
        return self.omega == 0.0


@dataclass(frozen=True)
class _FirstOrderModes:
    """Complex modes y' = lam y + g f of z = [q; q'] in the modal coordinates `shapes`."""

    shapes: NDArray[np.float64]  # (n_dof, e): u = shapes q
    lam: NDArray[np.complex128]  # (2e,)
    vectors: NDArray[np.complex128]  # (2e, 2e): z = vectors y
    inverse: NDArray[np.complex128]  # vectors^-1
    gain: NDArray[np.complex128]  # (2e, n_dof): y' = lam y + gain f
    omega: NDArray[np.float64]  # (e,) natural frequencies of the modal coordinates
    damping: NDArray[np.float64]  # (e, e) modal damping Phi^T C Phi


def modal_forms(system: System):
    """Split the system into second-order real modes and first-order complex modes.

    Classical damping: all modes second-order. Otherwise the rigid-body modes, when damping
    does not act on them (C Phi_r = 0 = C^T Phi_r, as for dampers between masses), stay
    second-order and the elastic modes go to the first-order form; else all go there.
    """
    modes = system.modes
    c_diag = np.diag(modes.modal_damping).copy()
    if modes.classical:
        return _SecondOrderModes(modes.shapes, modes.omega, c_diag), None
    rigid = modes.rigid
    shapes = modes.shapes
    second = None
    keep = np.ones(rigid.size, dtype=bool)
    if system.rigid_modes_free_of_damping:
        phi_r = shapes[:, rigid]
        second = _SecondOrderModes(phi_r, np.zeros(phi_r.shape[1]), np.zeros(phi_r.shape[1]))
        keep = ~rigid
    phi = shapes[:, keep]
    e = phi.shape[1]
    modal_c = modes.modal_damping[np.ix_(keep, keep)]
    # the state [s q; q'] with s = omega (1 for rigid modes): its eigenvectors are balanced,
    # so that their condition number measures a near-defective form, not a stiffness spread
    omega = modes.omega[keep]
    s = np.where(omega > 0, omega, 1.0)
    A = np.block([[np.zeros((e, e)), np.diag(s)], [-np.diag(omega**2 / s), -modal_c]])
    lam, balanced = scipy.linalg.eig(A)
    condition = np.linalg.cond(balanced)
    if not condition <= MAX_EIGENVECTOR_CONDITION:
        raise ValueError(
            "`system` has a (nearly) defective first-order form (eigenvector condition number "
            f"{condition:.3g}: two characteristic values nearly coincide, e.g. a critically "
            "damped mode under non-classical damping); use method 'statespace'"
        )
    lam = np.where(np.abs(lam) <= 1e-12 * np.abs(lam).max(initial=1.0), 0.0, lam)
    unscale = np.concatenate([1.0 / s, np.ones(e)])
    balanced_inverse = np.linalg.inv(balanced)
    vectors = unscale[:, None] * balanced  # z = [q; q'] = vectors y
    inverse = balanced_inverse / unscale[None, :]
    gain = balanced_inverse[:, e:] @ phi.T
    return second, _FirstOrderModes(phi, lam, vectors, inverse, gain, modes.omega[keep], modal_c)


# ---------------------------------------------------------------------------------------
# The solver
# ---------------------------------------------------------------------------------------


def solve_sam(
    system: System,
    t: NDArray[np.float64],
    load,
    u0: NDArray[np.float64],
    v0: NDArray[np.float64],
    *,
    interpolation: str = "trig",
    pad: int = 0,
    jump_average: bool = False,
    workers: int | None = None,
    dofs=None,
) -> Response:
    """The spectral analysis method (SAM): the paper's, for any viscous damping and mode.

    Options
    -------
    interpolation : {"trig", "zoh", "foh", "exact"}
        How the force is read between samples: ``"trig"``, the samples' real trigonometric
        interpolant (the paper's); ``"zoh"`` / ``"foh"``, held constant / linear between
        samples (the readings of ``scipy.signal.lsim``); ``"exact"``, a `PiecewiseLinear`
        force itself (breakpoints and jumps anywhere).
    pad : int
        ``"trig"`` only: append `pad` samples in which the force returns smoothly (a
        half-cosine) from its last value to its first, and solve over the longer period.
        The interpolant then has no jump at the period's end to ring into the response;
        the result is still exact for the interpolant of the padded record.
    jump_average : bool
        ``"trig"`` only: at a sample that falls on a jump of a `PiecewiseLinear` force, use
        the mean of the values before and after the jump (where a Fourier series converges)
        instead of the later value.
    workers : int, optional
        Threads for `scipy.fft` (default: one).

    Notes
    -----
    Period ``T = n_t dt``. With ``"trig"``, ``"zoh"`` and ``"foh"`` a `PiecewiseLinear` or
    callable force is used at the samples (the right-hand value at a jump). Velocity comes
    from the spectra; acceleration from the equation of motion at the samples (in modal
    coordinates, through the spectra, when only some dofs are asked for or the modes are
    truncated). A batch of forces (B, n_dof, n_t) is solved in one vectorised pass.

    Raises
    ------
    ValueError
        If a DFT bin falls on the natural frequency of an undamped mode (the periodic part
        does not exist there: change the period), or the first-order form is defective.
    """
    cases = getattr(load, "batch", None) or 1
    with one_blas_thread(cases * (t.size // 2 + 1)):
        return _solve_sam(system, t, load, u0, v0, interpolation, pad, jump_average, workers, dofs)


solve_sam.native_batch = True


def _solve_sam(system, t, load, u0, v0, interpolation, pad, jump_average, workers, dofs):
    check.check_choice(interpolation, "interpolation", INTERPOLATIONS)
    exact_load = _exact_load(load, interpolation)
    # more padding than the record itself is never needed (N // 4 is plenty)
    pad = check.whole_number(pad, "pad", low=0, high=MAX_PAD_FACTOR * t.size)
    jump_average = check.flag(jump_average, "jump_average")
    if workers is not None:
        workers = check.whole_number(workers, "workers", low=1)
    if (pad or jump_average) and interpolation != "trig":
        raise ValueError("`pad` and `jump_average` apply to `interpolation` 'trig' only")
    n_out = t.size
    dt = (t[-1] - t[0]) / (n_out - 1)
    f = load.at(t)
    if jump_average and isinstance(load, PiecewiseLinear):
        f = 0.5 * (f + load.left(t))
    batched = f.ndim == 3
    f = f if batched else f[np.newaxis]
    u0, v0 = np.atleast_2d(u0), np.atleast_2d(v0)
    if pad:
        f = _padded(f, pad)
        t = t[0] + dt * np.arange(n_out + pad)
    out = np.arange(system.n_dof) if dofs is None else np.asarray(dofs)
    # the modal forms depend on the system only: worked out once per System
    second, first = system.memo_latest("sam modal forms", None, lambda: modal_forms(system))
    # Eq. (57c, d) use Phi^-1 = Phi^T M: the modal initial conditions need M u0, M v0
    mu0, mv0 = (system.M @ u0.T).T, (system.M @ v0.T).T  # small: (n, n) @ (n, batch)
    # a batch goes through in chunks of about CHUNK_BYTES of spectra, which stay in cache
    chunk = max(1, CHUNK_BYTES // (16 * f.shape[1] * t.size))
    if chunk < f.shape[0]:
        u, velocity, acceleration = (np.empty((f.shape[0], out.size, n_out)) for _ in range(3))
    for start in range(0, f.shape[0], chunk):
        cases = slice(start, start + chunk)
        spectrum = _Spectrum(t, dt, f[cases], interpolation, exact_load, out, workers, system)
        if system.truncated:
            spectrum.a_needed = True  # the physical equation of motion needs every mode
        if second is not None:
            _add_second_order(spectrum, second, mu0[cases], mv0[cases])
        if first is not None:
            _add_first_order(spectrum, first, mu0[cases], mv0[cases])
        if chunk >= f.shape[0]:
            u, velocity, acceleration = spectrum.finish(system, n_out)
        else:
            u[cases], velocity[cases], acceleration[cases] = spectrum.finish(system, n_out)
        del spectrum
    if system.static_correction is not None:
        # the quasi-static response of the modes left out
        u += system.static_correction(f[..., :n_out])[:, out]
    if not batched:
        u, velocity, acceleration = u[0], velocity[0], acceleration[0]
    modes = system.modes
    info = {
        "N": t.size,
        "dt": dt,
        "period": t.size * dt,
        "interpolation": interpolation,
        "pad": pad,
        "natural_frequencies": modes.omega,
        "damping_ratios": modes.zeta,
        "classical": modes.classical,
        "modes": system.truncation,
        "dofs": out,
    }
    return Response(t[:n_out], u, velocity, acceleration, "sam", info)


def _padded(f, pad):
    """Append `pad` samples going from the last value back to the first along a half-cosine."""
    s = np.arange(1, pad + 1) / (pad + 1)
    blend = 0.5 * (1 - np.cos(np.pi * s))
    tail = f[..., -1:] + (f[..., :1] - f[..., -1:]) * blend
    return np.concatenate([f, tail], axis=-1)


def _exact_load(load, interpolation):
    if interpolation != "exact":
        return None
    if not isinstance(load, PiecewiseLinear):
        raise ValueError(
            "`interpolation` 'exact' needs a PiecewiseLinear force; for array samples use "
            "'foh' (straight lines between samples) or 'zoh' (held values)"
        )
    return load


class _Spectrum:
    """The force's spectrum and the response spectra being accumulated (rfft bins).

    Layout: modes or dofs first, then the batch of load cases, then bins (or samples), so
    that mapping modes to dofs is one matrix product over all cases. The modal spectra of
    each group of modes are mapped to the output dofs as they are added, so that the only
    arrays of size n_t are those of the output dofs.
    """

    def __init__(self, t, dt, f, interpolation, exact_load, out, workers, system=None):
        self.system = system
        self.t, self.dt, self.f = t, dt, f
        self.n = t.size
        self.interpolation = interpolation
        self.exact_load = exact_load
        self.out = out
        self.workers = workers
        # w_n, exp(-i w_n dt), its square and i w_n: shared by all modes
        self.omega, self.back, self.back2, self.i_omega, self.omega2, self.trig = _bins(self.n, dt)
        # Eq. (31a): spectra of the force, of the dofs that carry one
        by_dof = np.moveaxis(f, 0, 1)  # (n_dof, batch, n_t), a view
        carries = (by_dof.max(axis=(1, 2)) != 0) | (by_dof.min(axis=(1, 2)) != 0)
        self.loaded = np.flatnonzero(carries)
        self.batch = f.shape[0]
        if self.loaded.size < carries.size:
            by_dof = by_dof[self.loaded]
        self.force = scipy.fft.rfft(by_dof, axis=-1, workers=workers)  # (loaded, batch, bins)
        self.weights = _weights(self.n)
        # with all dofs out, a comes from the physical equation of motion at the samples;
        # for a subset, from the modal one through the spectra (it needs no other dof)
        self.a_needed = not np.array_equal(out, np.arange(f.shape[1]))
        self.spectra = {"u": None, "v": None, "a": None}  # output-dof spectra, accumulated
        self.extras = []  # time-domain terms: (shapes_out, q, q_dot, q_ddot)

    @property
    def held(self) -> bool:
        return self.interpolation != "trig"

    def plan(self, name, compute):
        """What depends on the system and the grid only, kept on the System for the next
        solve on the same grid (like an FFT plan; one grid per system is kept)."""
        return self.system.memo_latest(f"{name}, {self.interpolation}", (self.n, self.dt), compute)

    @property
    def tau(self):
        """Time since t0 at the samples."""
        return self.t - self.t[0]

    def modal_force(self, projection):
        """Spectra of the modal forces ``projection @ f`` (projection: (m, n_dof)): (m, batch, bins)."""
        force = self.force.reshape(self.loaded.size, self.batch * self.omega.size)
        modal = matmul_new(projection[:, self.loaded], force, complex)
        return modal.reshape(projection.shape[0], self.batch, self.omega.size)

    def value_at_t0(self, spectra):
        """(1/N) sum over all N bins: the value at t0 of the signal with these rfft spectra.

        spectra (m, batch, bins) -> (batch, m).
        """
        flat = spectra.reshape(-1, spectra.shape[-1])
        total = matmul_new(flat, self.weights[:, None], complex)[:, 0]
        return (total.real / self.n).reshape(spectra.shape[:-1]).T

    def mean_force(self, projection):
        """The mean over the record of the modal forces ``projection @ f``: (batch, m)."""
        return (projection[:, self.loaded] @ self.force[:, :, 0].real).T / self.n

    def add_spectra(self, quantity, term):
        """Add output-dof spectra (n_out, batch, bins) to a quantity."""
        if self.spectra[quantity] is None:
            self.spectra[quantity] = term
        else:
            self.spectra[quantity] += term

    def project(self, rows, modal, coefficients=None, factors=None):
        """``rows @ modal`` plus, per case, ``sum_k rows[:, k] coefficients[b, j, k] factors[j, k]``.

        rows (n_out, m) mode shapes at the output dofs; modal (m, batch, bins) spectra of each
        case; coefficients (batch, J, m) and factors (J, m, bins): per-case multiples of
        per-mode factors shared by all cases (the transient's 1/den and w/den). Returns
        (n_out, batch, bins), by one matrix product for a single case and two for a batch.
        """
        m, batch, bins = modal.shape
        n_out = rows.shape[0]
        term = matmul_new(rows, modal.reshape(m, batch * bins), complex)
        if coefficients is not None:
            blocks = coefficients.shape[1]
            # weights[o, b, (j, k)] = rows[o, k] coefficients[b, j, k]
            weights = rows[:, None, None, :] * coefficients[None, :, :, :]
            gemm_into(
                term.reshape(n_out * batch, bins),
                weights.reshape(n_out * batch, blocks * m),
                factors.reshape(blocks * m, bins),
            )
        return term.reshape(n_out, batch, bins)

    def one_step(self, A, B):
        """Phi, Gamma0, Gamma1 (first-order hold) of one step: A (m, s, s), B (m, s, 1)."""
        phi, gamma0, gamma1 = (
            x[0]
            for x in _one_step(A.tobytes(), A.shape, A.dtype.str, B.tobytes(), B.shape, self.dt)
        )
        return phi, gamma0[..., 0], gamma1[..., 0]

    def hold_coefficients(self, A, B):
        """Phi, Gamma0, Gamma1 of this hold over one step: A (m, s, s), B (m, s, 1)."""
        phi, gamma0, gamma1 = self.one_step(A, B)
        if self.interpolation == "zoh":
            gamma1 = np.zeros_like(gamma1)
        return phi, gamma0, gamma1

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
        points = np.concatenate([t[affected], t[affected + 1], inner[np.isin(interval[~on_sample], affected)]])
        owner = np.concatenate([affected, affected, interval[~on_sample][np.isin(interval[~on_sample], affected)]])
        order = np.lexsort((points, owner))
        points, owner = points[order], owner[order]
        same = owner[1:] == owner[:-1]  # consecutive points of one interval bound a piece
        starts, ends, piece_owner = points[:-1][same], points[1:][same], owner[:-1][same]
        column = np.searchsorted(affected, piece_owner)  # which affected interval
        first = np.ones(piece_owner.size, dtype=bool)
        first[1:] = piece_owner[1:] != piece_owner[:-1]
        rank = np.arange(piece_owner.size) - np.maximum.accumulate(np.where(first, np.arange(first.size), 0))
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

    def finish(self, system, n_out):
        """Inverse FFTs (eq. 36, 62) plus the time-domain terms; acceleration from the EOM.

        Returns u, v, a as (batch, n_out, n_t) arrays.
        """
        results = {}
        for quantity in ("u", "v", "a"):
            spectra = self.spectra.pop(quantity)
            if spectra is None:
                if quantity == "a" and not self.a_needed:
                    continue
                spectra = np.zeros((self.out.size, self.batch, self.omega.size), dtype=complex)
            results[quantity] = scipy.fft.irfft(spectra, n=self.n, axis=-1, workers=self.workers)
            del spectra
        u, v = results["u"], results["v"]
        a = results.get("a")
        for rows, q, q_dot, q_ddot in self.extras:  # (r, batch, n_t) modal time series
            _add_modes(u, rows, q)
            _add_modes(v, rows, q_dot)
            if a is not None:
                _add_modes(a, rows, q_ddot)
        u, v = u[..., :n_out], v[..., :n_out]
        if a is None:
            # the equation of motion at the samples, in physical coordinates (all dofs here)
            f = np.moveaxis(self.f[..., :n_out], 0, 1)
            a = system.acceleration(
                f.reshape(f.shape[0], -1), u.reshape(u.shape[0], -1), v.reshape(v.shape[0], -1)
            ).reshape(u.shape)
        else:
            a = a[..., :n_out]
        return tuple(np.moveaxis(x, 0, 1) for x in (u, v, a))


def _add_modes(out, rows, modal):
    """out (n_out, batch, n) += rows (n_out, r) @ modal (r, batch, n), in place."""
    r = modal.shape[0]
    gemm_into(out.reshape(out.shape[0], -1), rows, np.ascontiguousarray(modal).reshape(r, -1))


@functools.lru_cache(maxsize=32)
def _one_step(a_bytes, a_shape, a_dtype, b_bytes, b_shape, dt):
    """`foh_coefficients` for one step, kept for the next solve with the same modes and dt
    (matrix exponentials of a few small matrices, but a fixed cost worth not repeating)."""
    A = np.frombuffer(a_bytes, dtype=a_dtype).reshape(a_shape)
    B = np.frombuffer(b_bytes, dtype=float).reshape(b_shape)
    result = foh_coefficients(A, B, np.array([dt]))
    for x in result:
        x.setflags(write=False)
    return result


@functools.lru_cache(maxsize=8)
def _weights(n_samples: int):
    """`hermitian_weights` as a complex array (for a complex matrix-vector product)."""
    weights = hermitian_weights(n_samples).astype(complex)
    weights.setflags(write=False)
    return weights


@functools.lru_cache(maxsize=8)
def _bins(n_samples: int, dt: float):
    """The rfft bin frequencies and the twiddles exp(-i w_n dt): a function of (N, dt) only,
    kept for the next call on the same grid as FFT libraries keep their plans."""
    omega = bin_frequencies(n_samples, dt)
    back = np.exp(-1j * omega * dt)
    back2 = back * back
    # cos and sin of w_n dt and 2 w_n dt, contiguous for the real arithmetic
    trig = tuple(np.ascontiguousarray(x) for x in (back.real, -back.imag, back2.real, -back2.imag))
    tables = (omega, back, back2, 1j * omega, omega**2)
    for table in tables + trig:
        table.setflags(write=False)
    return tables + (trig,)  # omega, back, back2, i omega, omega^2, (cos, sin, cos 2, sin 2)


def _add_second_order(spectrum: _Spectrum, modes: _SecondOrderModes, mu0, mv0) -> None:
    """Real normal modes: periodic part, transient, and the time-domain terms of rigid modes.

    Each mode is q'' + c q' + omega^2 q = p(t), with characteristic values lam1, lam2
    (eq. 42) and transition matrix Phi = exp(A dt) over one sample. The transient (and, for
    a hold, the periodic part) is rational in w_n = exp(-i w_n dt) over the common
    denominator ``(1 - mu1 w_n)(1 - mu2 w_n) = 1 - tr(Phi) w_n + det(Phi) w_n^2``, so that
    the transient of every case is a combination of two per-mode factors, 1/den and w/den,
    and goes to the output dofs in the same matrix product as the periodic part.
    """
    shapes, omega_k, c = modes.shapes, modes.omega, modes.c
    dt, n = spectrum.dt, spectrum.n
    plan = spectrum.plan("second-order modes", lambda: _second_order_plan(spectrum, modes))
    lam1, lam2, phi, on_circle = plan["lam1"], plan["lam2"], plan["phi"], plan["on_circle"]
    slow = plan["time_domain"]  # rigid and slow modes: mean force and transient in time
    # Eq. (38)-(39): modal force and modal initial conditions (Phi^-1 = Phi^T M)
    p = spectrum.modal_force(shapes.T)  # (m, batch, bins)
    q0, q0_dot = mu0 @ shapes, mv0 @ shapes  # (batch, m)
    factors = plan["factors"]  # 1/den and w/den
    mean_drive = None
    if spectrum.held:
        periodic_q, periodic_v, mean_drive, resonant = _held_periodic(spectrum, modes, p, plan)
    else:
        resonant = None
        if on_circle is not None:  # the drive of each resonant pair's harmonic over a step
            k, bins = np.nonzero(on_circle)
            resonant = plan["harmonic_gains"][:, None, :] * p[k, :, bins][:, :, None]
        # Eq. (32)-(33) in modal coordinates: P_kn = F_kn / D_k(w_n), D_k as in eq. (10)
        # P = p / D, by the kept 1/D (in place when p is not needed again: modal acceleration)
        periodic_q = np.multiply(
            p, plan["compliance"][:, None, :], out=None if spectrum.a_needed else p
        )
        periodic_q[slow, :, 0] = 0.0
        # Eq. (35): spectra of the steady-state velocity
        periodic_v = periodic_q * spectrum.i_omega
    # Eq. (57c, d): what the transient must supply at t0 (divided by N)
    x0 = q0 - spectrum.value_at_t0(periodic_q)
    x0_dot = q0_dot - spectrum.value_at_t0(periodic_v)
    # Eq. (45)-(46) over the common denominator: H = (A - B w) / den, per case and mode
    num_a, num_b, num_a_dot, num_b_dot = _transient_numerators(
        omega_k, c, lam1, lam2, phi, x0, x0_dot, dt, n, slow
    )
    rows = shapes[spectrum.out]
    terms = {
        "u": (periodic_q, np.stack([num_a, -num_b], axis=1)),  # coefficients (batch, 2, m)
        "v": (periodic_v, np.stack([num_a_dot, -num_b_dot], axis=1)),
    }
    if spectrum.a_needed:
        # the modal equation of motion at the samples, bin by bin: q'' = p - c q' - omega^2 q
        p -= c[:, None, None] * periodic_v
        p -= (omega_k**2)[:, None, None] * periodic_q
        accel = [-c * num_a_dot - omega_k**2 * num_a, c * num_b_dot + omega_k**2 * num_b]
        terms["a"] = (p, np.stack(accel, axis=1))
    for quantity, (modal, coefficients) in terms.items():
        spectrum.add_spectra(quantity, spectrum.project(rows, modal, coefficients, factors))
    del periodic_q, periodic_v, factors
    if on_circle is not None:
        _transient_on_the_unit_circle(spectrum, on_circle, rows, omega_k, c, phi, x0, x0_dot)
        _resonant_pairs_in_time(spectrum, shapes, omega_k, c, on_circle, resonant)
    if slow.any():
        if mean_drive is None:  # trig: the mean force is a constant, held exactly
            _, gamma0, _ = spectrum.one_step(*_second_order_matrices(omega_k[slow], c[slow]))
            mean_drive = spectrum.mean_force(shapes.T[slow])[..., None] * gamma0
        else:
            mean_drive = mean_drive[:, slow]
        _time_domain_modes(
            spectrum, shapes[:, slow], omega_k[slow], c[slow], x0[:, slow], x0_dot[:, slow],
            mean_drive,
        )


def _inverse_denominator(trace, det, lam1, lam2, spectrum, skip, out):
    """1 / ((1 - mu1 w_n)(1 - mu2 w_n)) per mode and bin into `out`, and the resonant
    (mode, bin) pairs: where a factor is small (a lightly or un-damped characteristic value
    on or next to a bin, or aliased onto one), below max(UNIT_CIRCLE_GUARD, RESONANT_BIN / N).

    `skip` marks the modes whose bin 0 is handled in the time domain (rigid, slow).

    The quadratic form ``1 - tr w + det w^2`` (real coefficients, so real arithmetic) is
    cheap; where a factor is small it loses digits, and there the denominator is rebuilt
    from the factors in expm1 form. Where a factor is (nearly) zero the common-denominator
    form of the transient is 0/0, and the split into a periodic part and a transient
    cancels digits: those pairs get 0 here; their transient takes a division-free form
    (`_transient_on_the_unit_circle`) and their periodic part is replaced by the exact
    response to that bin's harmonic in the time domain (`_resonant_pairs_in_time`).
    """
    w, dt = spectrum.omega, spectrum.dt
    cos1, sin1, cos2, sin2 = spectrum.trig  # w = cos - i sin
    shape = (trace.size, w.size)
    real = np.multiply(trace[:, None], cos1)
    np.subtract(1.0, real, out=real)
    scratch = np.multiply(det[:, None], cos2)
    real += scratch
    imag = np.multiply(det[:, None], sin2)  # minus the imaginary part of den
    np.multiply(trace[:, None], sin1, out=scratch)
    imag -= scratch
    np.multiply(real, real, out=scratch)
    size = np.multiply(imag, imag)
    size += scratch
    with np.errstate(divide="ignore", invalid="ignore"):  # 0/0 only where fixed below
        np.divide(real, size, out=real)
        np.divide(imag, size, out=imag)
    out.real, out.imag = real, imag  # conj(den) / |den|^2
    del real, imag, size, scratch
    on_circle = np.zeros(shape, dtype=bool)
    for lam in (lam1, lam2):
        for k, bins in _bins_near(lam, w, dt, max(1e-3, 2 * RESONANT_BIN / spectrum.n)):
            if skip[k]:
                bins = bins[bins != 0]
            f1 = _unit_circle_factor(lam1[k], w[bins], dt)
            f2 = _unit_circle_factor(lam2[k], w[bins], dt)
            guard = max(UNIT_CIRCLE_GUARD, RESONANT_BIN / spectrum.n)
            vanishing = np.minimum(np.abs(f1), np.abs(f2)) < guard
            on_circle[k, bins] |= vanishing
            with np.errstate(divide="ignore", invalid="ignore"):
                out[..., k, bins] = np.where(vanishing, 0.0, 1.0 / (f1 * f2))
    out[..., skip, 0] = 1.0
    return on_circle if on_circle.any() else None


def _bins_near(lam, w, dt, radius):
    """(mode, bins) where |1 - exp((lam - i w_n) dt)| < radius, found without scanning all
    bins: only a characteristic value within `radius` of the unit circle can come close,
    and then only at the bins whose angle w_n dt is within about `radius` of its own."""
    n_bins = w.size
    step = w[1] * dt if n_bins > 1 else np.pi  # 2 pi / N
    for k in np.flatnonzero(np.abs(lam.real) * dt < radius):
        angle = np.mod(lam[k].imag * dt + np.pi, 2 * np.pi) - np.pi  # in (-pi, pi]
        centre = abs(angle) / step
        half = int(np.ceil(2 * radius / step)) + 2
        bins = np.arange(max(0, int(centre) - half), min(n_bins, int(centre) + half + 1))
        if bins.size == 0:
            continue
        bins = bins[np.abs(_unit_circle_factor(lam[k], w[bins], dt)) < radius]
        if bins.size:
            yield k, bins


#: Below this |1 - mu w_n| (or RESONANT_BIN / N, where a mode resonates with bin n over the
#: record), the DFT of a transient is taken in a division-free form.
UNIT_CIRCLE_GUARD = 1e-6
RESONANT_BIN = 1.0


def _transient_on_the_unit_circle(spectrum, on_circle, rows, omega_k, c, phi, x0, x0_dot):
    """Eq. (45)-(46) at the (mode, bin) pairs the common-denominator form leaves out.

    There a characteristic value is (nearly) on the unit circle, mu w_n ~ 1, and the DFT of
    the transient ``sum_r w_n^r Phi^r x_h0`` is taken without dividing by 1 - mu w_n (nor
    by lam1 - lam2: critical damping too), as the top-right block of
    ``[[w_n Phi, I], [0, I]]^N``, whose top-right block is ``sum_{r<N} (w_n Phi)^r``.
    """
    back, n = spectrum.back, spectrum.n
    p11, p12, p21, p22 = phi
    for k in np.unique(np.nonzero(on_circle)[0]):
        bins = np.flatnonzero(on_circle[k])
        block = np.zeros((bins.size, 4, 4), dtype=complex)
        block[:, :2, :2] = back[bins, None, None] * np.array([[p11[k], p12[k]], [p21[k], p22[k]]])
        block[:, :2, 2:] = block[:, 2:, 2:] = np.eye(2)
        total = np.linalg.matrix_power(block, n)[:, :2, 2:]  # (bins, 2, 2)
        start = np.stack([x0[:, k], x0_dot[:, k]])  # (2, batch)
        h, h_dot = np.einsum("nij,jb->ibn", total, start.astype(complex))  # (batch, bins)
        values = {"u": h, "v": h_dot}
        if spectrum.a_needed:
            values["a"] = -c[k] * h_dot - omega_k[k] ** 2 * h
        for quantity, value in values.items():
            spectrum.spectra[quantity][:, :, bins] += rows[:, k, None, None] * value[None, :, :]


def _second_order_matrices(omega_k, c):
    """A (m, 2, 2) and B (m, 2, 1) of the modal first-order forms [q, q']' = A [q, q'] + B p."""
    m = omega_k.size
    A = np.zeros((m, 2, 2))
    A[:, 0, 1], A[:, 1, 0], A[:, 1, 1] = 1.0, -(omega_k**2), -c
    B = np.zeros((m, 2, 1))
    B[:, 1, 0] = 1.0
    return A, B


def _second_order_plan(spectrum, modes):
    """The per-mode, per-bin factors of the real normal modes on a grid: characteristic
    values, Phi over one step, 1/den and w/den of the transient, and the periodic part's
    D(w_n) (trig) or hold multipliers (zoh, foh, exact); the modes solved in the time domain
    (rigid, and slow for this record: |lam| T < SLOW_MODE) and the resonant (mode, bin)
    pairs, whose periodic part is taken in the time domain (zero here)."""
    omega_k, c = modes.omega, modes.c
    m = omega_k.size
    w, back, dt = spectrum.omega, spectrum.back, spectrum.dt
    lam1, lam2 = characteristic_values(omega_k, c)
    slow = modes.rigid | (np.minimum(np.abs(lam1), np.abs(lam2)) * spectrum.n * dt < SLOW_MODE)
    phi = free_response_matrix(omega_k, c, dt)
    p11, p12, p21, p22 = phi
    factors = np.empty((2, m, w.size), dtype=complex)
    on_circle = _inverse_denominator(
        p11 + p22, np.exp(-c * dt), lam1, lam2, spectrum, slow, factors[0]
    )
    np.multiply(factors[0], back, out=factors[1])
    plan = {
        "lam1": lam1,
        "lam2": lam2,
        "phi": phi,
        "factors": factors,
        "on_circle": on_circle,
        "time_domain": slow,
    }
    if not spectrum.held:
        dynamic_stiffness = np.empty((m, w.size), dtype=complex)
        np.subtract(omega_k[:, None] ** 2, spectrum.omega2, out=dynamic_stiffness.real)
        np.multiply(c[:, None], w, out=dynamic_stiffness.imag)
        dynamic_stiffness[slow, 0] = 1.0  # the mean force on a slow mode: time domain
        if on_circle is not None:
            dynamic_stiffness[on_circle] = 1.0
        compliance = np.divide(1.0, dynamic_stiffness, out=dynamic_stiffness)  # 1/D
        if on_circle is not None:
            compliance[on_circle] = 0.0  # resonant pairs: time domain
            A, B = _second_order_matrices(omega_k, c)
            plan["harmonic_gains"] = _harmonic_gains(A, B, on_circle, w, dt)
        plan["compliance"] = compliance
        return plan
    A, B = _second_order_matrices(omega_k, c)
    _, gamma0, gamma1 = spectrum.hold_coefficients(A, B)
    inverse = factors[0]  # 0 at the resonant pairs: their periodic part is in time
    adjugate = np.stack([np.stack([p22, -p12], -1), np.stack([-p21, p11], -1)], -2)
    g, h = gamma0 - gamma1, gamma1
    a0, a1, a2 = h, g - np.einsum("mij,mj->mi", adjugate, h), -np.einsum("mij,mj->mi", adjugate, g)
    cos1, sin1, cos2, sin2 = spectrum.trig
    multipliers = np.empty((2, m, w.size), dtype=complex)
    for component in (0, 1):
        # (a0 + a1 w + a2 w^2) / den, with w = cos - i sin
        polynomial = multipliers[component]
        np.multiply(a1[:, component, None], cos1, out=polynomial.real)
        polynomial.real += a2[:, component, None] * cos2
        polynomial.real += a0[:, component, None]
        np.multiply(a1[:, component, None], sin1, out=polynomial.imag)
        polynomial.imag += a2[:, component, None] * sin2
        np.negative(polynomial.imag, out=polynomial.imag)
        polynomial *= inverse
    plan.update(
        A=A,
        B=B,
        gamma0=gamma0,
        gamma1=gamma1,
        adjugate=adjugate,
        multipliers=multipliers,
    )
    return plan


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


def _held_periodic(spectrum, modes, p, plan):
    """Periodic solution of x_{r+1} = Phi x_r + d_r for a held force, per mode.

    ``d_r = Gamma0 f_r + Gamma1 (f_{r+1} - f_r)`` has the spectrum ``(g + h z_n) p_n`` with
    g = Gamma0 - Gamma1, h = Gamma1, z_n = exp(i w_n dt) (the cyclic shift; the wrap-around
    term d_{N-1} never reaches a sample). With ``(z - Phi)^-1 = w (I - w adj(Phi)) / den``:
    ``X_n = (a0 + a1 w + a2 w^2) p_n / den``, a0 = h, a1 = g - adj(Phi) h, a2 = -adj(Phi) g
    (the plan's multipliers). Returns the displacement and velocity spectra
    (m, batch, bins), the mean drive of each mode (batch, m, 2), and the drive spectra
    ``(g + h z_n) p_n`` (+ exact corrections) at the resonant pairs (pairs, batch, 2) or None.
    """
    slow, n, back = plan["time_domain"], spectrum.n, spectrum.back
    inverse, gamma0, gamma1 = plan["factors"][0], plan["gamma0"], plan["gamma1"]
    multipliers = plan["multipliers"]
    periodic_q = p * multipliers[0][:, None, :]
    periodic_v = p * multipliers[1][:, None, :]
    mean_drive = gamma0[None] * spectrum.mean_force(modes.shapes.T)[..., None]  # (batch, m, 2)
    corrections = spectrum.exact_corrections(plan["A"], plan["B"], gamma0, gamma1, modes.shapes.T)
    if corrections is not None:  # (m, 2, bins): the exact terms of split intervals
        mean_drive = mean_drive + corrections[None, :, :, 0].real / n
        adjusted = corrections - back * np.einsum("mij,mjn->min", plan["adjugate"], corrections)
        periodic_q += (back * adjusted[:, 0] * inverse)[:, None, :]
        periodic_v += (back * adjusted[:, 1] * inverse)[:, None, :]
    periodic_q[slow, :, 0] = 0.0  # the mean drive of a rigid or slow mode: time domain
    periodic_v[slow, :, 0] = 0.0
    resonant = None
    if plan["on_circle"] is not None:
        k, bins = np.nonzero(plan["on_circle"])
        hold = (gamma0 - gamma1)[k] + gamma1[k] / back[bins, None]  # (pairs, 2)
        resonant = hold[:, None, :] * p[k, :, bins][:, :, None]
        if corrections is not None:
            resonant = resonant + corrections[k, :, bins][:, None, :]
    return periodic_q, periodic_v, mean_drive, resonant


def _transient_numerators(omega_k, c, lam1, lam2, phi, x0, x0_dot, dt, n, skip):
    """A, B (displacement) and A', B' (velocity) of H = (A - B w)/den, per (case, mode).

    Separated characteristic values: the paper's constants a1, a2 (eq. 58-60) and
    X_j = (1 - mu_j^N) / (1 - mu_j w) (eq. 46), so A = a1 c1 + a2 c2 and
    B = a1 c1 mu2 + a2 c2 mu1 with c_j = 1 - mu_j^N. Near-critical modes: the same sum
    written with the transition matrix, ``(I - w adj(Phi)) (I - Phi^N) x_h0``, which never
    divides by lam1 - lam2. Rigid and slow modes (`skip`): zero here (time domain).
    """
    p11, p12, p21, p22 = phi
    separated = (np.abs(lam1 - lam2) >= SEPARATION * omega_k) & ~skip
    near_critical = ~separated & ~skip
    num_a = np.zeros(x0.shape, dtype=complex)
    num_b, num_a_dot, num_b_dot = np.zeros_like(num_a), np.zeros_like(num_a), np.zeros_like(num_a)
    if separated.any():
        k = separated
        l1, l2 = lam1[k], lam2[k]
        # Eq. (58)-(60), with Xbar = N
        a1, a2 = transient_constants(l1, l2, n * x0[:, k], n * x0_dot[:, k], float(n))
        mu1, mu2 = np.exp(l1 * dt), np.exp(l2 * dt)
        c1, c2 = -np.expm1(n * l1 * dt), -np.expm1(n * l2 * dt)
        num_a[:, k] = a1 * c1 + a2 * c2
        num_b[:, k] = a1 * c1 * mu2 + a2 * c2 * mu1
        num_a_dot[:, k] = a1 * l1 * c1 + a2 * l2 * c2
        num_b_dot[:, k] = a1 * l1 * c1 * mu2 + a2 * l2 * c2 * mu1
    if near_critical.any():
        k = near_critical
        n11, n12, n21, n22 = free_response_matrix(omega_k[k], c[k], n * dt)
        e0 = x0[:, k] - (n11 * x0[:, k] + n12 * x0_dot[:, k])
        e1 = x0_dot[:, k] - (n21 * x0[:, k] + n22 * x0_dot[:, k])
        num_a[:, k], num_a_dot[:, k] = e0, e1
        num_b[:, k] = p22[k] * e0 - p12[k] * e1
        num_b_dot[:, k] = -p21[k] * e0 + p11[k] * e1
    return num_a, num_b, num_a_dot, num_b_dot


def _time_domain_modes(spectrum, shapes_r, omega_r, c_r, x0, x0_dot, mean_drive):
    """Rigid and slow modes: their transient and their response to the mean drive, exactly.

    Over one sample the mode's state x = [q, q'] advances as ``x_{r+1} = Phi x_r + d`` with
    d the mean drive (trig: the constant mean force held over the step, Gamma0 p_mean;
    holds: the mean of the one-step input terms): the states of ``s_{r+1} = E s_r`` with
    ``s = [x, d]`` and ``E = [[Phi, I], [0, I]]`` (no division, no cancellation between a
    large periodic part and its transient).
    """
    r = omega_r.size
    step = np.zeros((r, 4, 4))
    step[:, :2, :2] = _transition_matrices(omega_r, c_r, spectrum.dt)
    step[:, :2, 2:] = step[:, 2:, 2:] = np.eye(2)
    start = np.empty((r, 4, x0.shape[0]))
    start[:, 0], start[:, 1] = x0.T, x0_dot.T
    start[:, 2:] = np.moveaxis(mean_drive, 0, -1).real  # (r, 2, batch)
    _add_time_domain_states(spectrum, shapes_r, omega_r, c_r, step, start)


def _resonant_pairs_in_time(spectrum, shapes, omega_k, c, on_circle, drives):
    """The exact response of each resonant (mode k, bin n) pair to the harmonic of bin n.

    The harmonic drives the mode's one-step recurrence with ``Re(D z_n^r)`` (z_n =
    exp(i w_n dt), D the drive spectrum times w_n / N), from rest: the states of
    ``s_{r+1} = E s_r`` with ``s = [x, Re G, Im G]``, ``G_r = D z^r`` and
    ``E = [[Phi, I, 0], [0, cos I, -sin I], [0, sin I, cos I]]``. Near resonance this
    grows like t, as it should, without the split into a (nearly unbounded) periodic part
    and a transient that cancels it.
    """
    k, bins = np.nonzero(on_circle)
    angle = spectrum.omega[bins] * spectrum.dt
    cos, sin = np.cos(angle)[:, None, None], np.sin(angle)[:, None, None]
    eye = np.eye(2)
    step = np.zeros((k.size, 6, 6))
    step[:, :2, :2] = _transition_matrices(omega_k[k], c[k], spectrum.dt)
    step[:, :2, 2:4] = eye
    step[:, 2:4, 2:4], step[:, 2:4, 4:] = cos * eye, -sin * eye
    step[:, 4:, 2:4], step[:, 4:, 4:] = sin * eye, cos * eye
    drives = drives * (spectrum.weights[bins].real / spectrum.n)[:, None, None]
    start = np.zeros((k.size, 6, drives.shape[1]))
    start[:, 2:4], start[:, 4:] = np.moveaxis(drives.real, 1, 2), np.moveaxis(drives.imag, 1, 2)
    _add_time_domain_states(spectrum, shapes[:, k], omega_k[k], c[k], step, start)


def _transition_matrices(omega, c, dt):
    """Phi = exp(A dt) of each mode as an (m, 2, 2) array."""
    p11, p12, p21, p22 = free_response_matrix(omega, c, dt)
    return np.stack([np.stack([p11, p12], -1), np.stack([p21, p22], -1)], -2)


def _add_time_domain_states(spectrum, shapes_r, omega_r, c_r, step, start):
    """States s_r = E^r s_0 at every sample, by doubling, into the time-domain terms.

    ``s_{k..2k-1} = E^k s_{0..k-1}``: log2 N products of the small matrices. `step`
    (r, s, s), `start` (r, s, batch); the first two components are q and q'.
    """
    n = spectrum.n
    states = np.empty(start.shape + (n,))
    states[..., 0] = start
    filled, power = 1, step
    while filled < n:
        count = min(filled, n - filled)
        states[..., filled : filled + count] = np.einsum(
            "rij,rjbk->ribk", power, states[..., :count]
        )
        filled += count
        power = power @ power
    q, q_dot = states[:, 0], states[:, 1]
    # q'' = p - c q' - omega^2 q: the force is in the spectral part, the rest of these terms here
    q_ddot = -c_r[:, None, None] * q_dot - (omega_r**2)[:, None, None] * q
    spectrum.extras.append((shapes_r[spectrum.out], q, q_dot, q_ddot))


def _reduced_exponent(lam, w, dt):
    """(lam - i w_n) dt reduced modulo 2 pi i to |Im| <= pi (exp of it is unchanged).

    `lam` (m,) and `w` (bins,) give (m, bins); a scalar `lam` gives (bins,).
    """
    lam, w = np.asarray(lam), np.asarray(w)
    if lam.ndim == 1:
        lam = lam[:, None]
    alpha = (lam - 1j * w) * dt
    return alpha - 2j * np.pi * np.round(alpha.imag / (2 * np.pi))


def _unit_circle_factor(lam, w, dt):
    """1 - exp((lam - i w_n) dt), to full relative accuracy (reduced argument, expm1)."""
    return -np.expm1(_reduced_exponent(lam, w, dt))


def _add_first_order(spectrum: _Spectrum, modes: _FirstOrderModes, mu0, mv0) -> None:
    """Complex modes of the first-order form: periodic part and transient (non-classical).

    Arrays (2e, batch, bins): y' = lam y + g f for each complex mode, z = [q; q'] = V y.
    """
    w, back, dt, n = spectrum.omega, spectrum.back, spectrum.dt, spectrum.n
    lam, vectors = modes.lam, modes.vectors
    e = modes.shapes.shape[1]
    zero = np.abs(lam) * n * dt < SLOW_MODE  # zero and slow values: mean drive in time
    factor = _unit_circle_factor(lam, w, dt)
    # resonant (mode, bin) pairs: the periodic part of that harmonic is taken in time
    resonant = np.abs(factor) < max(UNIT_CIRCLE_GUARD, RESONANT_BIN / n)
    resonant[zero, 0] = False
    drive = spectrum.modal_force(modes.gain)  # (2e, batch, bins)
    mean_drive = (modes.gain[:, spectrum.loaded] @ spectrum.force[:, :, 0]).T / n  # (batch, 2e)
    if spectrum.held:
        A = lam[:, None, None]
        B = np.ones((lam.size, 1, 1))
        _, gamma0, gamma1 = spectrum.hold_coefficients(A, B)
        # d_r = (g + h z_n) y-input, and (z - mu)^-1 = w / (1 - mu w)
        hold = gamma0 - gamma1 + gamma1 / back[None, :]  # (2e, bins)
        corrections = spectrum.exact_corrections(A, B, gamma0, gamma1, modes.gain)
        drive = drive * hold[:, None, :]
        if corrections is not None:
            drive = drive + corrections[:, 0][:, None, :]
        mean_drive = drive[:, :, 0].T / n
        resonant_drive = drive.transpose(0, 2, 1)[resonant]  # (pairs, batch)
        drive[zero, :, 0] = 0.0
        factor[zero, 0] = 1.0
        factor[resonant] = np.inf
        periodic = drive * (back / factor)[:, None, :]
    else:
        resonant_drive = drive.transpose(0, 2, 1)[resonant]
        denominator = 1j * w[None, :] - lam[:, None]
        drive[zero, :, 0] = 0.0
        denominator[zero, 0] = 1.0
        denominator[resonant] = np.inf
        periodic = drive / denominator[:, None, :]
        if n % 2 == 0:
            # the Nyquist term is a cosine: half at +w and half at -w
            nyquist = w[-1]
            half = 0.5 * (1 / (1j * nyquist - lam) + 1 / (-1j * nyquist - lam))
            half[resonant[:, -1]] = 0.0
            periodic[..., -1] = drive[..., -1] * half[:, None]
    size = 2 * e

    def to_state(x):  # vectors @ x over modes, for every case and bin
        return (vectors @ x.reshape(size, -1)).reshape(x.shape)

    state_periodic = to_state(periodic)  # spectra of z = [q; q']
    z0 = np.concatenate([mu0 @ modes.shapes, mv0 @ modes.shapes], axis=-1)  # (batch, 2e)
    constants = (z0 - spectrum.value_at_t0(state_periodic)) @ modes.inverse.T  # (batch, 2e)
    spectral_constants = np.where(zero, 0.0, constants)
    transient = spectral_constants.T[:, :, None] * geometric_dft(lam, w, dt, n)[:, None, :]
    state = state_periodic + to_state(transient)
    q, q_dot = state[:e], state[e:]
    rows = modes.shapes[spectrum.out]
    spectrum.add_spectra("u", spectrum.project(rows, q))
    spectrum.add_spectra("v", spectrum.project(rows, q_dot))
    if spectrum.a_needed:
        q_ddot = spectrum.modal_force(modes.shapes.T)
        q_ddot -= (modes.damping @ q_dot.reshape(e, -1)).reshape(q_dot.shape)
        q_ddot -= (modes.omega**2)[:, None, None] * q
        spectrum.add_spectra("a", spectrum.project(rows, q_ddot))
    if zero.any():
        # y' = lam y + g f with a constant mean drive g: y = c e^{lam t} + g t phi1(lam t)
        # (trig), y_r = c mu^r + g (mu^r - 1) / (mu - 1) (holds, g the mean one-step input)
        tau, slow_lam = spectrum.tau, lam[zero][:, None]
        ramp = tau * phi1(slow_lam * tau)
        if spectrum.held:
            ramp = ramp / (dt * phi1(slow_lam * dt))
        y = mean_drive.T[zero][:, :, None] * ramp[:, None, :]  # (slow, batch, n_t)
        y += constants.T[zero][:, :, None] * np.exp(slow_lam * tau)[:, None, :]
        z = (vectors[:, zero] @ y.reshape(y.shape[0], -1)).real.reshape(size, y.shape[1], n)
        q_t, q_dot_t = z[:e], z[e:]
        q_ddot_t = -(modes.damping @ q_dot_t.reshape(e, -1)).reshape(q_dot_t.shape)
        q_ddot_t -= (modes.omega**2)[:, None, None] * q_t
        spectrum.extras.append((rows, q_t, q_dot_t, q_ddot_t))
    if resonant.any():
        y = _resonant_complex_modes(spectrum, lam, resonant, resonant_drive)
        k = np.nonzero(resonant)[0]
        z = np.einsum("sp,pbt->sbt", vectors[:, k], y).real  # (2e, batch, n_t)
        q_t, q_dot_t = z[:e], z[e:]
        q_ddot_t = -(modes.damping @ q_dot_t.reshape(e, -1)).reshape(q_dot_t.shape)
        q_ddot_t -= (modes.omega**2)[:, None, None] * q_t
        spectrum.extras.append((rows, q_t, q_dot_t, q_ddot_t))


def _resonant_complex_modes(spectrum, lam, resonant, drive):
    """The exact response of complex mode k, from rest, to the harmonic of bin n, for each
    resonant pair, times the bin's weight / N: (pairs, batch, n_t).

    ``y' = lam y + D e^{i w t}`` gives ``y = D t e^{i w t} phi1((lam - i w) t)`` (trig; the
    Nyquist term of an even N is a cosine: the mean of the responses to +w and -w), and
    ``y_{r+1} = mu y_r + D z^r`` gives ``y_r = D z^(r-1) r phi1(r a) / phi1(a)`` with
    ``a = (lam - i w) dt`` reduced (holds): no division by lam - i w, which may be 0.
    """
    k, bins = np.nonzero(resonant)
    w, dt, n = spectrum.omega[bins][:, None], spectrum.dt, spectrum.n
    lam_k = lam[k][:, None]
    weight = (spectrum.weights[bins].real / n)[:, None, None]
    if spectrum.held:
        alpha = _reduced_exponent(lam_k, w, dt)  # (pairs, 1)
        r = np.arange(n)[None, :]
        shape = np.exp(1j * w * (r - 1) * dt) * r * phi1(r * alpha) / phi1(alpha)
    else:
        tau = spectrum.tau[None, :]
        shape = tau * np.exp(1j * w * tau) * phi1((lam_k - 1j * w) * tau)
        nyquist = (n % 2 == 0) & (bins == spectrum.omega.size - 1)
        if nyquist.any():
            other = tau * np.exp(-1j * w * tau) * phi1((lam_k + 1j * w) * tau)
            shape = np.where(nyquist[:, None], 0.5 * (shape + other), shape)
    return weight * drive[:, :, None] * shape[:, None, :]
