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

from dataclasses import dataclass

import numpy as np
import scipy.fft
import scipy.linalg
from numpy.typing import NDArray

from specdyn import _validation as check
from specdyn._exact import foh_coefficients, group_steps
from specdyn.loads import PiecewiseLinear
from specdyn.response import Response
from specdyn.system import System, characteristic_values

INTERPOLATIONS = ("trig", "zoh", "foh", "exact")
#: Modes whose two characteristic values are closer than this (relative to omega) use the
#: 2x2 matrix form of the transient instead of the paper's eigen-form (near-critical damping).
SEPARATION = 0.1
#: |D(w_n)| (or |det(z_n - Phi)|) below this fraction of its scale is a resonance.
RESONANCE_RTOL = 1e-10
#: The eigenvector matrix of the first-order form may have at most this condition number.
MAX_EIGENVECTOR_CONDITION = 1e8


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
    alpha = (np.asarray(lam)[:, np.newaxis] - 1j * np.asarray(omega)[np.newaxis, :]) * dt
    alpha = alpha - 2j * np.pi * np.round(alpha.imag / (2 * np.pi))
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


def phi1(z):
    """(e^z - 1) / z, 1 at z = 0, without loss of digits."""
    z = np.asarray(z)
    small = np.abs(z) < 1e-300
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(small, 1.0, np.expm1(z) / np.where(small, 1.0, z))


def phi2(z):
    """(e^z - 1 - z) / z^2, 1/2 at z = 0, without loss of digits (series for small |z|)."""
    z = np.asarray(z)
    small = np.abs(z) < 0.5
    series = np.zeros_like(z, dtype=np.result_type(z, float))
    term = np.full_like(series, 0.5)
    for k in range(3, 22):
        series = series + term
        term = term * z / k
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        direct = (np.expm1(z) - z) / np.where(small, 1.0, z) ** 2
    return np.where(small, series, direct)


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
    A = np.block([[np.zeros((e, e)), np.eye(e)], [-np.diag(modes.omega[keep] ** 2), -modal_c]])
    lam, vectors = scipy.linalg.eig(A)
    condition = np.linalg.cond(vectors)
    if not condition <= MAX_EIGENVECTOR_CONDITION:
        raise ValueError(
            "`system` has a (nearly) defective first-order form (eigenvector condition number "
            f"{condition:.3g}: two characteristic values nearly coincide, e.g. a critically "
            "damped mode under non-classical damping); use method 'statespace'"
        )
    lam = np.where(np.abs(lam) <= 1e-12 * np.abs(lam).max(initial=1.0), 0.0, lam)
    inverse = np.linalg.inv(vectors)
    gain = inverse[:, e:] @ phi.T
    return second, _FirstOrderModes(phi, lam, vectors, inverse, gain)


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

    Notes
    -----
    Period ``T = n_t dt``. With ``"trig"``, ``"zoh"`` and ``"foh"`` a `PiecewiseLinear` or
    callable force is used at the samples (the right-hand value at a jump). Velocity comes
    from the spectra, acceleration from the equation of motion at the samples.

    Raises
    ------
    ValueError
        If a DFT bin falls on the natural frequency of an undamped mode (the periodic part
        does not exist there: change the period), or the first-order form is defective.
    """
    check.check_choice(interpolation, "interpolation", INTERPOLATIONS)
    exact_load = _exact_load(load, interpolation)
    if not isinstance(pad, (int, np.integer)) or isinstance(pad, bool) or pad < 0:
        raise ValueError(f"`pad` must be a non-negative integer; got {pad!r}")
    if (pad or jump_average) and interpolation != "trig":
        raise ValueError("`pad` and `jump_average` apply to `interpolation` 'trig' only")
    n_out = t.size
    dt = (t[-1] - t[0]) / (n_out - 1)
    f = load.at(t)
    if jump_average and isinstance(load, PiecewiseLinear):
        f = 0.5 * (f + load.left(t))
    if pad:
        f = _padded(f, pad)
        t = t[0] + dt * np.arange(n_out + pad)
    n_samples = t.size
    spectrum = _Spectrum(t, dt, f, interpolation, exact_load)
    second, first = modal_forms(system)
    if second is not None:
        _add_second_order(spectrum, second, system.M @ u0, system.M @ v0)
    if first is not None:
        _add_first_order(spectrum, first, system.M @ u0, system.M @ v0)
    # Eq. (30), (36), (62): one inverse FFT of periodic part plus transient, per quantity
    u = (scipy.fft.irfft(spectrum.u, n=n_samples, axis=-1) + spectrum.u_time)[:, :n_out]
    velocity = (scipy.fft.irfft(spectrum.v, n=n_samples, axis=-1) + spectrum.v_time)[:, :n_out]
    acceleration = system.acceleration(f[:, :n_out], u, velocity)
    modes = system.modes
    info = {
        "N": n_samples,
        "dt": dt,
        "period": n_samples * dt,
        "interpolation": interpolation,
        "pad": pad,
        "natural_frequencies": modes.omega,
        "damping_ratios": modes.zeta,
        "classical": modes.classical,
    }
    return Response(t[:n_out], u, velocity, acceleration, "sam", info)


def _padded(f, pad):
    """Append `pad` samples going from the last value back to the first along a half-cosine."""
    s = np.arange(1, pad + 1) / (pad + 1)
    blend = 0.5 * (1 - np.cos(np.pi * s))
    tail = f[:, -1:] + (f[:, :1] - f[:, -1:]) * blend[None, :]
    return np.concatenate([f, tail], axis=1)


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
    """The force's spectrum and the response spectra being accumulated (rfft bins)."""

    def __init__(self, t, dt, f, interpolation, exact_load):
        self.t, self.dt, self.f = t, dt, f
        self.n = t.size
        self.interpolation = interpolation
        self.exact_load = exact_load
        self.omega = bin_frequencies(self.n, dt)
        self.z = np.exp(1j * self.omega * dt)
        # Eq. (31a): spectra of the force
        self.force = scipy.fft.rfft(f, axis=-1)
        self.weights = hermitian_weights(self.n)
        self.tau = t - t[0]
        n_dof = f.shape[0]
        self.u = np.zeros((n_dof, self.omega.size), dtype=complex)
        self.v = np.zeros_like(self.u)
        self.u_time = np.zeros((n_dof, self.n))
        self.v_time = np.zeros((n_dof, self.n))

    @property
    def held(self) -> bool:
        return self.interpolation != "trig"

    def value_at_t0(self, spectra):
        """(1/N) sum over all N bins: the value at t0 of the signal with these rfft spectra."""
        return (spectra @ self.weights).real / self.n

    def hold_drive(self, A, B, modal_force, projection):
        """Spectra D_n of the one-step input terms d_r of ``x_{r+1} = Phi x_r + d_r``.

        For a force linear from f_r to f_{r+1}: ``d_r = Gamma0 f_r + Gamma1 (f_{r+1} - f_r)``,
        whose DFT is ``(Gamma0 + Gamma1 (z_n - 1)) F_n`` (the cyclic shift f_{r+1} -> z_n F_n;
        the wrap-around term d_{N-1} never reaches a sample). Zero-order hold: Gamma1 = 0.
        For ``"exact"``, the intervals with breakpoints inside get their exact terms.

        A (m, s, s), B (m, s, 1), modal_force (m, n_bins) -> (m, s, n_bins), and Phi (m, s, s);
        `projection` (m, n_dof) maps the force on the dofs to the m modal inputs.
        """
        phi, gamma0, gamma1 = (x[0] for x in foh_coefficients(A, B, np.array([self.dt])))
        slope = 0.0 if self.interpolation == "zoh" else (self.z - 1)[None, None, :]
        drive = (gamma0 + gamma1 * slope) * modal_force[:, None, :]
        if self.exact_load is not None:
            drive = drive + self._exact_corrections(A, B, gamma0, gamma1, projection)
        return drive, phi

    def _exact_corrections(self, A, B, gamma0, gamma1, projection):
        """DFT of (exact d_r - linear d_r) over the intervals that a breakpoint splits."""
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
            return 0.0
        corrections = np.zeros(gamma0.shape[:2] + (affected.size,), dtype=complex)
        for column, r in enumerate(affected):
            inner = knots[(knots > t[r]) & (knots < t[r + 1])]
            edges = np.concatenate([[t[r]], inner, [t[r + 1]]])
            steps, index = group_steps(np.diff(edges))
            sub_phi, sub_g0, sub_g1 = foh_coefficients(A, B, steps)
            state = np.zeros(gamma0.shape[:2], dtype=complex)
            for j, (a, b) in enumerate(zip(edges[:-1], edges[1:])):
                fa = projection @ load.at([a])[:, 0]
                fb = projection @ load.left([b])[:, 0]
                k = index[j]
                state = np.einsum("mij,mj->mi", sub_phi[k], state)
                state = (
                    state + sub_g0[k][..., 0] * fa[:, None] + sub_g1[k][..., 0] * (fb - fa)[:, None]
                )
            fa, fb = projection @ self.f[:, r], projection @ self.f[:, r + 1]
            linear = gamma0[..., 0] * fa[:, None] + gamma1[..., 0] * (fb - fa)[:, None]
            corrections[..., column] = state - linear
        phase = np.exp(-1j * np.outer(affected * self.dt, self.omega))  # (n_affected, n_bins)
        return corrections @ phase


def _add_second_order(spectrum: _Spectrum, modes: _SecondOrderModes, mu0, mv0) -> None:
    """Real normal modes: periodic part, transient, and the time-domain terms of rigid modes."""
    shapes, omega_k, c = modes.shapes, modes.omega, modes.c
    rigid = modes.rigid
    w = spectrum.omega
    # Eq. (38)-(39): modal force and modal initial conditions (Phi^-1 = Phi^T M)
    modal_force = shapes.T @ spectrum.force
    q0, q0_dot = shapes.T @ mu0, shapes.T @ mv0
    mean_force = modal_force[:, 0].real / spectrum.n
    if spectrum.held:
        A = np.zeros((omega_k.size, 2, 2))
        A[:, 0, 1], A[:, 1, 0], A[:, 1, 1] = 1.0, -(omega_k**2), -c
        B = np.zeros((omega_k.size, 2, 1))
        B[:, 1, 0] = 1.0
        drive, phi = spectrum.hold_drive(A, B, modal_force, shapes.T)
        mean_drive = drive[:, :, 0].real / spectrum.n
        drive[rigid, :, 0] = 0.0  # the mean drive of a rigid mode: time domain below
        # periodic solution of x_{r+1} = Phi x_r + d_r: (z_n I - Phi)^-1 D_n
        z = spectrum.z[None, :]
        det = z**2
        for lam in characteristic_values(omega_k, c):
            factor = _unit_circle_factor(lam, w, spectrum.dt)
            scale = np.abs(lam)[:, None] * spectrum.dt + 0 * factor.real
            _check_resonance(factor, scale, rigid, w, omega_k, "mode", held=True)
            det = det * factor
        det[rigid, 0] = 1.0
        p11, p12, p21, p22 = (phi[:, i, j, None] for i, j in ((0, 0), (0, 1), (1, 0), (1, 1)))
        periodic_q = ((z - p22) * drive[:, 0] + p12 * drive[:, 1]) / det
        periodic_v = (p21 * drive[:, 0] + (z - p11) * drive[:, 1]) / det
    else:
        # Eq. (32)-(33) in modal coordinates: P_kn = F_kn / D_k(w_n), D_k as in eq. (10)
        dynamic_stiffness = omega_k[:, None] ** 2 - w[None, :] ** 2 + 1j * c[:, None] * w[None, :]
        dynamic_stiffness[rigid, 0] = 1.0  # the mean force on a rigid mode: time domain below
        modal_force = np.where(rigid[:, None] & (np.arange(w.size) == 0), 0, modal_force)
        scale = np.maximum(omega_k[:, None] ** 2, w[None, :] ** 2)
        _check_resonance(dynamic_stiffness, scale, rigid, w, omega_k, "mode", held=False)
        periodic_q = modal_force / dynamic_stiffness
        # Eq. (35): spectra of the steady-state velocity
        periodic_v = 1j * w * periodic_q
    # Eq. (57c, d): what the transient must supply at t0
    n = spectrum.n
    d = n * (q0 - spectrum.value_at_t0(periodic_q))
    v = n * (q0_dot - spectrum.value_at_t0(periodic_v))
    h, h_dot = _second_order_transient(spectrum, omega_k, c, d, v, rigid)
    spectrum.u += shapes @ (periodic_q + h)
    spectrum.v += shapes @ (periodic_v + h_dot)
    if rigid.any():
        tau = spectrum.tau
        c_r = c[rigid, None]
        p11, p12, p21, p22 = free_response_matrix(0.0, c_r, tau[None, :])
        q = p11 * d[rigid, None] / n + p12 * v[rigid, None] / n
        q_dot = p21 * d[rigid, None] / n + p22 * v[rigid, None] / n
        if spectrum.held:
            q_m, q_dot_m = _held_mean_response(p11, p12, p21, p22, mean_drive[rigid])
        else:
            # the mean force on a rigid mode: q = f_mean t^2 phi2(-c t), q' = f_mean t phi1(-c t)
            q_m = mean_force[rigid, None] * tau**2 * phi2(-c_r * tau).real
            q_dot_m = mean_force[rigid, None] * tau * phi1(-c_r * tau).real
        spectrum.u_time += shapes[:, rigid] @ (q + q_m)
        spectrum.v_time += shapes[:, rigid] @ (q_dot + q_dot_m)


def _held_mean_response(p11, p12, p21, p22, mean_drive):
    """Response of x_{r+1} = Phi x_r + d (constant d, x_0 = 0): x_r = sum_{j<r} Phi^j d."""

    def shifted_cumsum(x):
        out = np.zeros_like(x)
        out[:, 1:] = np.cumsum(x[:, :-1], axis=1)
        return out

    d0, d1 = mean_drive[:, 0, None], mean_drive[:, 1, None]
    q = shifted_cumsum(p11 * d0 + p12 * d1)
    q_dot = shifted_cumsum(p21 * d0 + p22 * d1)
    return q, q_dot


def _second_order_transient(spectrum, omega_k, c, d, v, rigid):
    """Spectra of the modal transient q_h and of its derivative (eq. 45-46, 54).

    Separated characteristic values: the paper's eigen-form a1 X(lam1) + a2 X(lam2).
    Near-critical modes: the same DFT written as ``(I - w Phi)^-1 (I - Phi^N) c`` with
    ``w = exp(-i w_n dt)``, which never divides by lam1 - lam2. Rigid modes: time domain.
    """
    w, dt, n = spectrum.omega, spectrum.dt, spectrum.n
    lam1, lam2 = characteristic_values(omega_k, c)
    separated = (np.abs(lam1 - lam2) >= SEPARATION * omega_k) & ~rigid
    near_critical = ~separated & ~rigid
    h = np.zeros((omega_k.size, w.size), dtype=complex)
    h_dot = np.zeros_like(h)
    if separated.any():
        l1, l2 = lam1[separated], lam2[separated]
        # Eq. (58)-(60), with Xbar = N; eq. (46) for X_kn, Y_kn
        a1, a2 = transient_constants(l1, l2, d[separated], v[separated], float(n))
        x1 = geometric_dft(l1, w, dt, n)
        x2 = geometric_dft(l2, w, dt, n)
        # Eq. (45)/(54)
        h[separated] = a1[:, None] * x1 + a2[:, None] * x2
        h_dot[separated] = (a1 * l1)[:, None] * x1 + (a2 * l2)[:, None] * x2
    if near_critical.any():
        om, cc = omega_k[near_critical], c[near_critical]
        x0, x0_dot = d[near_critical] / n, v[near_critical] / n
        n11, n12, n21, n22 = free_response_matrix(om, cc, n * dt)
        e0 = x0 - (n11 * x0 + n12 * x0_dot)
        e1 = x0_dot - (n21 * x0 + n22 * x0_dot)
        p11, p12, p21, p22 = (x[:, None] for x in free_response_matrix(om, cc, dt))
        back = np.exp(-1j * w * dt)[None, :]
        l1, l2 = lam1[near_critical], lam2[near_critical]
        det = _unit_circle_factor(l1, w, dt) * _unit_circle_factor(l2, w, dt)
        e0, e1 = e0[:, None], e1[:, None]
        h[near_critical] = ((1 - back * p22) * e0 + back * p12 * e1) / det
        h_dot[near_critical] = (back * p21 * e0 + (1 - back * p11) * e1) / det
    return h, h_dot


def _unit_circle_factor(lam, w, dt):
    """1 - exp((lam - i w_n) dt), to full relative accuracy (reduced argument, expm1)."""
    alpha = (lam[:, None] - 1j * w[None, :]) * dt
    alpha = alpha - 2j * np.pi * np.round(alpha.imag / (2 * np.pi))
    return -np.expm1(alpha)


def _add_first_order(spectrum: _Spectrum, modes: _FirstOrderModes, mu0, mv0) -> None:
    """Complex modes of the first-order form: periodic part and transient (non-classical)."""
    w, n = spectrum.omega, spectrum.n
    lam, vectors = modes.lam, modes.vectors
    e = modes.shapes.shape[1]
    zero = lam == 0
    modal_force = modes.gain @ spectrum.force  # (2e, n_bins)
    if spectrum.held:
        A = lam[:, None, None]
        B = np.ones((lam.size, 1, 1))
        drive, phi = spectrum.hold_drive(A, B, modal_force, modes.gain)
        drive = drive[:, 0, :]
        mean_drive = drive[:, 0] / n
        factor = _unit_circle_factor(lam, w, spectrum.dt)
        scale = np.abs(lam)[:, None] * spectrum.dt + 0 * factor.real
        _check_resonance(factor, scale, zero, w, np.abs(lam), "complex mode", held=True)
        denominator = spectrum.z[None, :] * factor  # z_n - mu = z_n (1 - mu / z_n)
        drive[zero, 0] = 0.0
        denominator[zero, 0] = 1.0
        periodic = drive / denominator
    else:
        denominator = 1j * w[None, :] - lam[:, None]
        mean_drive = modal_force[:, 0] / n
        drive = modal_force.copy()
        drive[zero, 0] = 0.0
        denominator[zero, 0] = 1.0
        scale = np.maximum(np.abs(lam)[:, None], np.abs(w)[None, :])
        _check_resonance(denominator, scale, zero, w, np.abs(lam), "complex mode", held=False)
        periodic = drive / denominator
        if n % 2 == 0:
            # the Nyquist term is a cosine: half at +w and half at -w
            nyquist = w[-1]
            periodic[:, -1] = (
                drive[:, -1] * 0.5 * (1 / (1j * nyquist - lam) + 1 / (-1j * nyquist - lam))
            )
    state_periodic = vectors @ periodic  # spectra of z = [q; q']
    z0 = np.concatenate([modes.shapes.T @ mu0, modes.shapes.T @ mv0])
    constants = modes.inverse @ (z0 - spectrum.value_at_t0(state_periodic))
    transient = constants[:, None] * geometric_dft(lam, w, spectrum.dt, n)
    state = state_periodic + vectors @ transient
    spectrum.u += modes.shapes @ state[:e]
    spectrum.v += modes.shapes @ state[e:]
    if zero.any():
        # y' = g f with a constant mean drive: y = mean t (trig), y_r = r mean (holds)
        ramp = spectrum.tau if not spectrum.held else np.arange(n, dtype=float)
        y = mean_drive[zero, None] * ramp[None, :]
        z = (vectors[:, zero] @ y).real
        spectrum.u_time += modes.shapes @ z[:e]
        spectrum.v_time += modes.shapes @ z[e:]


def _check_resonance(factor, scale, skip, omega, frequency, label, held) -> None:
    """Refuse a DFT bin on an undamped natural frequency, where the periodic part is singular.

    `factor` (modes, bins) vanishes at a resonance; `scale` (modes, bins) is its size nearby;
    `skip` (modes,) marks zero characteristic values, whose bin 0 is handled in time domain.
    """
    small = np.abs(factor) <= RESONANCE_RTOL * scale
    small[skip, 0] = False
    if np.any(small):
        k, n = np.argwhere(small)[0]
        alias = " or one of its aliases" if held else ""
        raise ValueError(
            f"DFT bin n={n} (w={omega[n]:.6g} rad/s){alias} coincides with the undamped "
            f"natural frequency of {label} {k + 1} ({frequency[k]:.6g} rad/s): the periodic "
            "steady state does not exist; choose another period (a different number of samples)"
        )
