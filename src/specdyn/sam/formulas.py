"""The paper's formulas and the stable functions of a mode, in the paper's order.

The DFT convention is the paper's eq. (3)-(4) (numpy's): ``X_n = sum_r x_r exp(-i w_n t_r)``.
Nothing here depends on a system or a load: these are the pieces that the plans and the
per-load work are built from.
"""

from __future__ import annotations

import numpy as np
import scipy.fft
from numpy.typing import NDArray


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


def hermitian_sum(spectra: NDArray[np.complex128], n_samples: int) -> NDArray[np.complex128]:
    """``spectra @ hermitian_weights(n_samples)`` over the last axis, as a contiguous sum
    (twice the sum, less the bins that stand for themselves): no product, which a BLAS
    library might hand to its threads. spectra (..., bins) -> (...)."""
    total = 2.0 * spectra.sum(axis=-1) - spectra[..., 0]
    if n_samples % 2 == 0:
        total -= spectra[..., -1]
    return total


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
    alpha = reduced_exponent(np.asarray(lam), np.asarray(omega), dt)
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
    large (no overflow for heavy over-damping). Under-damped entries take the same formula
    in real arithmetic (cos and sin of the damped frequency), the rest in complex.
    """
    # (every entry depends on all three: the ufuncs broadcast them, no views needed)
    omega, c, tau = (np.asarray(x, dtype=float) for x in (omega, c, tau))
    damped = omega**2 - 0.25 * c**2  # omega_d^2 = -delta^2
    if np.all(damped > 0):
        return _under_damped_response(omega, c, tau, np.sqrt(damped))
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
        # the slower characteristic value mean + delta = -omega^2 / (delta - mean), without
        # the cancellation of -c/2 + sqrt(c^2/4 - omega^2) when c >> omega
        slower = np.where(large, -(omega**2) / np.where(large, delta - mean, 1), mean + delta)
        fast, slow = np.exp(slower * tau), np.exp((mean - delta) * tau)
        cosh = np.where(large, 0.5 * (fast + slow), cosh)
        sinhc = np.where(large, (fast - slow) / (2 * np.where(large, delta, 1)), sinhc)
    cosh, sinhc = cosh.real, sinhc.real
    return (cosh - mean * sinhc, sinhc, -(omega**2) * sinhc, cosh + mean * sinhc)


def _under_damped_response(omega, c, tau, omega_d):
    """`free_response_matrix` where every mode is under-damped (delta = i omega_d):
    cosh(delta tau) = cos(omega_d tau), sinh(delta tau)/delta = sin(omega_d tau)/omega_d."""
    mean = -0.5 * c
    growth = np.exp(mean * tau)
    angle = omega_d * tau
    cos = growth * np.cos(angle)
    sinc = growth * np.sin(angle) / omega_d
    return (cos - mean * sinc, sinc, -(omega**2) * sinc, cos + mean * sinc)


def reduced_exponent(lam, w, dt):
    """(lam - i w_n) dt reduced modulo 2 pi i to |Im| <= pi (exp of it is unchanged).

    `lam` (m,) and `w` (bins,) give (m, bins); a scalar `lam` gives (bins,).
    """
    lam, w = np.asarray(lam), np.asarray(w)
    if lam.ndim == 1:
        lam = lam[:, None]
    alpha = (lam - 1j * w) * dt
    return alpha - 2j * np.pi * np.rint(alpha.imag / (2 * np.pi))  # (np.round's ufunc)


def unit_circle_factor(lam, w, dt):
    """1 - exp((lam - i w_n) dt), to full relative accuracy (reduced argument, expm1)."""
    return -np.expm1(reduced_exponent(lam, w, dt))


def second_order_matrices(omega, c):
    """A (m, 2, 2) and B (m, 2, 1) of the modal first-order forms [q, q']' = A [q, q'] + B p."""
    m = omega.size
    A = np.zeros((m, 2, 2))
    A[:, 0, 1], A[:, 1, 0], A[:, 1, 1] = 1.0, -(omega**2), -c
    B = np.zeros((m, 2, 1))
    B[:, 1, 0] = 1.0
    return A, B


def transition_matrices(omega, c, dt):
    """Phi = exp(A dt) of each mode as an (m, 2, 2) array."""
    p11, p12, p21, p22 = free_response_matrix(omega, c, dt)
    return np.stack([np.stack([p11, p12], -1), np.stack([p21, p22], -1)], -2)


def step_response(omega, c, s, h):
    """The state of ``q'' + c q' + omega^2 q = f`` a time s after a node, from the state
    x0 there, under the force ``f = g0 + slope t`` (t from the node):
    ``x(s) = Phi(s) x0 + r0 g0 + r1 slope h``, for each (oscillator, s), as the entries
    (p11, p12, p21, p22), (r0u, r0v), (r1u, r1v).

    With A = [[0, 1], [-w^2, -c]] and b = [0, 1]: the unit force gives
    ``r0 = A^-1 (Phi - I) b = ((1 - Phi22 - c Phi12) / w^2, Phi12)`` and the ramp
    ``A^-1 (r0 - s b) / h``. Their round-off is eps / w^2 in absolute terms (that of a
    response to a unit force), though r0u, r1u themselves are small where w s is: use
    `specdyn.sam.plans.one_step` where their relative accuracy matters.
    """
    p11, p12, p21, p22 = free_response_matrix(omega, c, s)
    w2 = omega**2
    r0u = (1 - p22 - c * p12) / w2
    r1u = (s - p12 - c * r0u) / (w2 * h)
    return (p11, p12, p21, p22), (r0u, p12), (r1u, r0u / h)
