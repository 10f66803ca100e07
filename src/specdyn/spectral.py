"""The FFT-based spectral analysis method (SAM) of Lee, Kim & Cho (2005).

The equations are in the paper's order, with its numbers in the comments. The DFT
convention is the paper's eq. (3)-(4) (numpy's): ``X_n = sum_r x_r exp(-i w_n t_r)``.

What the result is: the samples are read as their real trigonometric interpolant (the
Nyquist term of an even N a cosine), which is periodic with T = N dt. The steady state
(the periodic solution for that interpolant) comes from the DFT, and the transient (a
homogeneous solution) is chosen so that the sum meets the initial conditions. The sum is
therefore the *exact* solution of the initial-value problem driven by the interpolant, at
every sample: there is no wrap-around error, and the transient need not decay within T.
The only error against another reading of the samples is that of the interpolation.
"""

from __future__ import annotations

import numpy as np
import scipy.fft
from numpy.typing import NDArray

from specdyn import _validation as check
from specdyn.response import Response
from specdyn.system import System

INTERPOLATIONS = ("trig",)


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
    lam: NDArray[np.complex128],
    d: NDArray[np.complex128],
    v: NDArray[np.complex128],
    x_bar: NDArray[np.complex128],
) -> NDArray[np.complex128]:
    """Eq. (58)-(60): ``a_k = (i/2) R_k (conj(lam_k) d_k - v_k)``, ``R_k = 1/(Im(lam_k) Xbar_k)``.

    `d` and `v` are the paper's eq. (57c, d) (N times the modal initial values still to
    be met by the transient); ``Xbar_k = sum_n X_kn`` equals N exactly.
    """
    r = 1.0 / (lam.imag * x_bar)
    return 0.5j * r * (np.conj(lam) * d - v)


def solve_sam(
    system: System,
    t: NDArray[np.float64],
    load,
    u0: NDArray[np.float64],
    v0: NDArray[np.float64],
    *,
    interpolation: str = "trig",
) -> Response:
    """The paper's spectral analysis method (SAM), Sections 3 and 4.

    Options
    -------
    interpolation : {"trig"}
        How the samples are read between samples: ``"trig"``, their real trigonometric
        interpolant (the paper's).

    Notes
    -----
    Needs classical damping and under-damped modes (0 <= zeta < 1, omega > 0). Period
    ``T = n_t dt``. A `PiecewiseLinear` or callable force is used at the samples (the
    right-hand value at a jump). Velocity comes from the spectra, acceleration from the
    equation of motion at the samples.
    """
    check.check_choice(interpolation, "interpolation", INTERPOLATIONS)
    modes = system.modes
    _require_paper_case(system)
    n_samples = t.size
    dt = (t[-1] - t[0]) / (n_samples - 1)
    shapes, omega_k, zeta = modes.shapes, modes.omega, modes.zeta
    f = load.at(t)

    # Eq. (31a): spectra of the force, projected on the modes (eq. 38-39)
    omega = bin_frequencies(n_samples, dt)
    modal_force = shapes.T @ scipy.fft.rfft(f, axis=-1)

    # Eq. (32)-(33) in modal coordinates: P_kn = F_kn / D_k(w_n), D_k as in eq. (10)
    dynamic_stiffness = (
        omega_k[:, None] ** 2
        - omega[None, :] ** 2
        + 2j * (zeta * omega_k)[:, None] * omega[None, :]
    )
    _require_regular(dynamic_stiffness, omega_k, omega)
    p = modal_force / dynamic_stiffness
    # Eq. (35): spectra of the steady-state velocity
    p_dot = 1j * omega * p

    # Eq. (57c, d): what the transient must supply at t0, with Phi^-1 = Phi^T M
    weights = hermitian_weights(n_samples)
    q0 = shapes.T @ system.M @ u0
    q0_dot = shapes.T @ system.M @ v0
    d = n_samples * q0 - (p @ weights).real
    v = n_samples * q0_dot - (p_dot @ weights).real

    # Eq. (42): characteristic values of the modal equations (41)
    lam = -zeta * omega_k + 1j * omega_k * np.sqrt(1 - zeta**2)
    # Eq. (46): X_kn for the rfft bins; Y_kn = conj(X_k,-n)
    x = geometric_dft(lam, omega, dt, n_samples)
    y = np.conj(geometric_dft(lam, -omega, dt, n_samples))
    # Eq. (58)-(60), with Xbar_k = N exactly
    a = transient_constants(lam, d, v, np.full(lam.shape, float(n_samples)))
    # Eq. (45)/(54): spectra of the modal transient and of its derivative
    h = a[:, None] * x + np.conj(a)[:, None] * y
    h_dot = (a * lam)[:, None] * x + np.conj(a * lam)[:, None] * y

    # Eq. (30), (36), (62): one inverse FFT of steady state plus transient, per quantity
    u = scipy.fft.irfft(shapes @ (p + h), n=n_samples, axis=-1)
    velocity = scipy.fft.irfft(shapes @ (p_dot + h_dot), n=n_samples, axis=-1)
    acceleration = system.acceleration(f, u, velocity)
    info = {
        "N": n_samples,
        "dt": dt,
        "period": n_samples * dt,
        "interpolation": interpolation,
        "natural_frequencies": omega_k,
        "damping_ratios": zeta,
    }
    return Response(t, u, velocity, acceleration, "sam", info)


def _require_paper_case(system: System) -> None:
    modes = system.modes
    if not modes.classical:
        raise ValueError(
            "`system` is not classically damped (C M^-1 K != K M^-1 C); the SAM here needs "
            "classical damping"
        )
    bad = np.flatnonzero(~((modes.omega > 0) & (modes.zeta < 1)))
    if bad.size:
        k = int(bad[0])
        kind = (
            "rigid-body"
            if modes.omega[k] == 0
            else f"over- or critically damped (zeta={modes.zeta[k]:.6g})"
        )
        raise ValueError(
            f"`system` mode {k + 1} is {kind}; the SAM here needs under-damped modes "
            "(0 <= zeta < 1) with omega > 0"
        )


def _require_regular(dynamic_stiffness, omega_k, omega) -> None:
    """Refuse a DFT bin on an undamped natural frequency, where D(w_n) is singular."""
    scale = np.maximum(omega_k[:, None] ** 2, omega[None, :] ** 2)
    small = np.abs(dynamic_stiffness) <= 1e-10 * scale
    if np.any(small):
        k, n = np.argwhere(small)[0]
        raise ValueError(
            f"DFT bin n={n} (w={omega[n]:.6g} rad/s) coincides with the undamped natural "
            f"frequency of mode {k + 1} ({omega_k[k]:.6g} rad/s): the periodic steady state "
            "does not exist; choose another period (a different number of samples)"
        )
