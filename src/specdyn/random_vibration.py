"""Random vibration: the stationary (and transient) response of a linear system to a
stationary scalar input given by its one-sided PSD in Hz (`specdyn.psd.PSD`).

The input is a ground acceleration ``a_g`` with influence vector r (the load is ``-M r
a_g``; u, v, a are relative, ``a_abs = a + r a_g``) or a force ``p s(t)`` of fixed
pattern p. Every output is a row acting on ``z = [u; v; a_abs; s; f_int]`` (``a_abs = a``
for a force; ``f_int = C v + K u`` plus the memory terms' forces). For an output y with one-sided PSD ``G_y(f)``, the spectral moments are in rad/s:
``m_k = integral_0^inf omega^k G_y(f) df``, ``omega = 2 pi f`` (so m0 is the variance,
m2 that of y', m4 that of y'').

Two paths, chosen by what the problem allows:

- *exact*: a rational PSD (white noise, Kanai-Tajimi) on a system with a finite
  first-order form (viscous damping, Maxwell and Hysteretic memory terms): the covariance
  of the filter-and-structure state solves ``A P + P A^T + (G0 / 2) B B^T = 0``
  (`scipy.linalg.solve_continuous_lyapunov`); m0, m2, m4 follow from P, and m1 from
  ``(2 / pi) Re c A log(i A) P c^T``;
- *quadrature*: a tabulated PSD or a non-rational memory term: ``integral G(f) z z^H df``
  over the exact FRF ``D(i omega)^-1``, by adaptive Gauss-Kronrod on batches of
  frequencies (`specdyn._quadrature`) with the table's points and the resonances as break
  points, each entry converged relative to its own size (`rtol`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from specdyn import _validation as check
from specdyn import kernels
from specdyn._random_exact import lyapunov_moments, quadratic, transient_moments
from specdyn._random_problem import Problem, build_problem
from specdyn._random_quadrature import quadrature_moments
from specdyn.psd import PSD
from specdyn.system import System

#: Euler-Mascheroni constant (Davenport's and Der Kiureghian's peak factors).
EULER_GAMMA = 0.5772156649015329
PEAK_METHODS = ("davenport", "vanmarcke", "der-kiureghian")


@dataclass(frozen=True)
class Moments:
    """Spectral moments ``m_k = integral_0^inf omega^k G_y(f) df`` (omega in rad/s) of
    each output of a name (inf where the integral diverges).

    Attributes
    ----------
    m0, m1, m2, m4 : ndarray
        The shape of the name's output ((n_dof,), () or (k,)).
    """

    m0: NDArray[np.float64]
    m1: NDArray[np.float64]
    m2: NDArray[np.float64]
    m4: NDArray[np.float64]


@dataclass(frozen=True)
class TransientVariance:
    """The response of a system at rest (or from deterministic initial conditions) to a
    stationary input switched on at t = 0.

    Attributes
    ----------
    t : ndarray (n_t,)
        Times (s).
    mean : dict of str to ndarray (n_t, ...)
        The mean of each output (from the initial conditions).
    variance : dict of str to ndarray (n_t, ...)
        The variance of each output about its mean.
    rms : dict of str to ndarray (n_t, ...)
        ``sqrt(variance + mean^2)``.
    covariance : ndarray (n_t, 2 n_dof, 2 n_dof)
        The covariance of [u, v].
    """

    t: NDArray[np.float64]
    mean: dict
    variance: dict
    rms: dict
    covariance: NDArray[np.float64]


@dataclass(frozen=True)
class RandomResponse:
    """The stationary response to a random input (see `random_response`).

    Attributes
    ----------
    rms : dict of str to ndarray
        RMS of each output: "u", "v", "a", "a_abs" (n_dof,), "drift" (n_dof,),
        "base_shear" (()) and the user's outputs; inf where the variance is infinite.
    variance : dict of str to ndarray
        The squares of `rms`.
    moments : dict of str to Moments
        m0, m1, m2, m4 (rad/s convention) of each output.
    crossing_rate : dict of str to ndarray
        Mean zero up-crossing rate ``nu_0 = sqrt(m2 / m0) / (2 pi)`` (Hz).
    peak_rate : dict of str to ndarray
        Mean rate of maxima ``sqrt(m4 / m2) / (2 pi)`` (Hz).
    bandwidth : dict of str to ndarray
        Vanmarcke's ``delta = sqrt(1 - m1^2 / (m0 m2))``.
    spectral_width : dict of str to ndarray
        Cartwright and Longuet-Higgins' ``epsilon = sqrt(1 - m2^2 / (m0 m4))``.
    covariance : ndarray (2 n_dof, 2 n_dof)
        The covariance of the first-order state [u, v].
    method : str
        "lyapunov" (exact) or "quadrature".
    info : dict
        What the computation used (the quadrature's error estimate, break points).
    problem : object
        The system, the PSD, the load pattern and every output's row (what `psd`,
        `cross_psd` and `transient` read).

    Examples
    --------
    A force of one-sided level G0 = 1 N^2/Hz on an oscillator (m, c, k) = (1, 0.4, 100):
    ``var u = G0 / (4 k c)`` (the two-sided ``pi S0 / (k c)`` with ``S0 = G0 / (4 pi)``).

    >>> import specdyn as sd
    >>> rr = sd.random_response(sd.System(1.0, 0.4, 100.0), sd.PSD.white(1.0), load=[1.0])
    >>> rr.method, rr.variance["u"].round(12), 1.0 / (4 * 100.0 * 0.4)
    ('lyapunov', array([0.00625]), 0.00625)
    """

    rms: dict
    variance: dict
    moments: dict
    crossing_rate: dict
    peak_rate: dict
    bandwidth: dict
    spectral_width: dict
    covariance: NDArray[np.float64]
    method: str
    info: dict = field(repr=False)
    problem: Problem = field(repr=False)

    def peak_factor(self, name: str, duration: float, method: str = "davenport"):
        """The expected peak of ``|y|`` over `duration` divided by its RMS.

        With ``n = nu_0 T`` (`crossing_rate` times `duration`) and ``delta`` the
        `bandwidth`:

        - "davenport" (Davenport 1964): ``sqrt(2 ln n) + 0.5772 / sqrt(2 ln n)``;
        - "vanmarcke" (Vanmarcke 1976, with ``delta_e = delta^1.2``):
          ``sqrt(2 ln{2 n [1 - exp(-delta^1.2 sqrt(pi ln(2 n)))]})``;
        - "der-kiureghian" (Der Kiureghian 1980): Davenport's with ``n_e = max(2.1,
          (1.63 delta^0.45 - 0.38) n)`` for ``delta < 0.69``, ``n_e = n`` otherwise.

        Parameters
        ----------
        name : str
            An output name (a key of `rms`).
        duration : float
            The duration T (s), ``> 0``.
        method : str, optional
            "davenport" (default), "vanmarcke" or "der-kiureghian".

        Returns
        -------
        ndarray
            The name's shape; NaN where the output is identically zero or its variance
            infinite, inf where its crossing rate is (a velocity under ideal white noise).

        Raises
        ------
        ValueError
            If the name or method is unknown, or ``n`` is too small for the formula
            (Davenport, Der Kiureghian: ``n <= 1``; Vanmarcke: its logarithm's argument
            ``<= 1``).

        References
        ----------
        A. G. Davenport, "Note on the distribution of the largest value of a random
        function with application to gust loading", Proc. ICE 28 (1964) 187-196.
        E. H. Vanmarcke, "Structural response to earthquakes", ch. 8 of Seismic Risk and
        Engineering Decisions (C. Lomnitz, E. Rosenblueth, eds.), Elsevier, 1976.
        A. Der Kiureghian, "Structural response to stationary excitation", J. Eng. Mech.
        Div. ASCE 106 (1980) 1195-1213.

        Examples
        --------
        >>> import specdyn as sd
        >>> rr = sd.random_response(sd.System(1.0, 0.4, 100.0), sd.PSD.white(1.0), load=[1.0])
        >>> round(float(rr.peak_factor("u", 20.0)[0]), 4)
        2.8502
        """
        check.check_choice(method, "method", PEAK_METHODS)
        T = check.number(duration, "duration", low=0.0, low_open=True)
        rate, delta = self._get(self.crossing_rate, name), self._get(self.bandwidth, name)
        n = rate * T
        variance = self._get(self.variance, name)
        zero = ~(variance > 0) | ~np.isfinite(variance) | np.isnan(n)
        n_ok = np.where(zero, 10.0, n)
        if method == "der-kiureghian":
            with np.errstate(invalid="ignore"):
                narrow = (1.63 * np.abs(delta) ** 0.45 - 0.38) * n_ok
            n_ok = np.where(delta < 0.69, np.maximum(2.1, narrow), n_ok)
        if method == "vanmarcke":
            with np.errstate(divide="ignore", invalid="ignore"):
                spread = np.sqrt(np.pi * np.log(2 * n_ok))
                argument = 2 * n_ok * -np.expm1(-(delta**1.2) * spread)
            if np.any(~(argument > 1) & ~zero & np.isfinite(n_ok) & ~np.isnan(delta)):
                raise ValueError(
                    f"`duration` {T:g} s is too short for Vanmarcke's peak factor of "
                    f"{name!r}: 2 n [1 - exp(-delta^1.2 sqrt(pi ln 2n))] <= 1 "
                    "(n = crossing rate x duration)"
                )
            with np.errstate(invalid="ignore"):
                factor = np.sqrt(2 * np.log(argument))
        else:
            if np.any(~(n_ok > 1)):
                raise ValueError(
                    f"`duration` {T:g} s is too short for the peak factor of {name!r}: "
                    "fewer than one zero up-crossing expected (n = crossing rate x "
                    "duration <= 1)"
                )
            with np.errstate(invalid="ignore"):
                root = np.sqrt(2 * np.log(n_ok))
                factor = root + EULER_GAMMA / root
        return np.where(zero, np.nan, factor)

    def expected_peak(self, name: str, duration: float, method: str = "davenport"):
        """The expected peak of ``|y|`` over `duration`: `peak_factor` times `rms`.

        Parameters
        ----------
        name : str
            An output name.
        duration : float
            The duration (s).
        method : str, optional
            As for `peak_factor`.

        Returns
        -------
        ndarray
            The name's shape (0 where the output is identically zero).

        Raises
        ------
        ValueError
            As for `peak_factor`.

        Examples
        --------
        Davenport's peak over 20 s of an oscillator whose crossing rate is ``sqrt(k/m) /
        (2 pi)`` under white noise, by hand:

        >>> import numpy as np, specdyn as sd
        >>> rr = sd.random_response(sd.System(1.0, 0.4, 100.0), sd.PSD.white(1.0), load=[1.0])
        >>> root = np.sqrt(2 * np.log(20.0 * 10.0 / (2 * np.pi)))
        >>> by_hand = (root + np.euler_gamma / root) * np.sqrt(1.0 / 160.0)
        >>> rr.expected_peak("u", 20.0).round(6), round(float(by_hand), 6)
        (array([0.225325]), 0.225325)
        """
        factor = self.peak_factor(name, duration, method)
        rms = self._get(self.rms, name)
        return np.where(rms > 0, factor * rms, 0.0)

    def psd(self, f_hz: ArrayLike, output) -> NDArray[np.float64]:
        """The one-sided PSD ``G_y(f)`` of an output.

        Parameters
        ----------
        f_hz : array_like (k,)
            Frequencies (Hz).
        output : tuple (str, int) or array_like (3 n_dof,)
            A dof of "u", "v", "a" or "a_abs", e.g. ``("u", 2)``, or a row acting on
            ``[u; v; a_abs]``.

        Returns
        -------
        ndarray (k,)
            ``|H_y(2 pi i f)|^2 G(f)``, in the output's unit squared per Hz.

        Raises
        ------
        ValueError
            If `f_hz` is not 1-D and ``>= 0``, or `output` is not a known output.

        Examples
        --------
        At f = 0 the displacement's PSD is ``G0 / k^2``:

        >>> import specdyn as sd
        >>> rr = sd.random_response(sd.System(1.0, 0.4, 100.0), sd.PSD.white(1.0), load=[1.0])
        >>> rr.psd([0.0], ("u", 0)).round(12)
        array([0.0001])
        """
        return self.cross_psd(f_hz, output, output).real

    def cross_psd(self, f_hz: ArrayLike, first, second) -> NDArray[np.complex128]:
        """The one-sided cross-PSD ``G_xy(f) = conj(H_x) H_y G(f)`` (Bendat and Piersol's
        convention) of two outputs x and y; ``G_(x-y) = G_xx + G_yy - 2 Re G_xy``.

        Parameters
        ----------
        f_hz : array_like (k,)
            Frequencies (Hz), ``>= 0``.
        first, second : tuple (str, int) or array_like (3 n_dof,)
            As `output` of `psd`.

        Returns
        -------
        ndarray of complex (k,)
            The cross-PSD at `f_hz`.

        Raises
        ------
        ValueError
            If `f_hz` is not 1-D and ``>= 0``, or an output is not a known output.

        Examples
        --------
        Velocity and displacement of one dof: ``conj(H) (i w H) G0 = i w |H|^2 G0``.

        >>> import numpy as np, specdyn as sd
        >>> rr = sd.random_response(sd.System(1.0, 0.4, 100.0), sd.PSD.white(1.0), load=[1.0])
        >>> w = 2 * np.pi
        >>> G_uv = rr.cross_psd([1.0], ("u", 0), ("v", 0))[0]
        >>> round(float(G_uv.imag), 12), round(float(w / abs(100.0 - w**2 + 0.4j * w) ** 2), 12)
        (0.001712422914, 0.001712422914)
        """
        problem = self.problem
        f = check.as_finite_array(f_hz, "f_hz")
        if f.ndim != 1 or np.any(f < 0):
            raise ValueError("`f_hz` must be 1-D and >= 0")
        rows = np.vstack([problem.row(first, "first"), problem.row(second, "second")])
        z = problem.transfer(2 * np.pi * f)
        y = z @ rows.T
        return np.conj(y[:, 0]) * y[:, 1] * problem.psd(f)

    def covariance_of(self, outputs: ArrayLike) -> NDArray[np.float64]:
        """The covariance of linear combinations ``y = E [u; v; a_abs]``.

        Parameters
        ----------
        outputs : array_like (k, 3 n_dof)
            E.

        Returns
        -------
        ndarray (k, k)
            inf on the diagonal where the variance is infinite.

        Raises
        ------
        ValueError
            If `outputs` does not have 3 n_dof columns.

        Examples
        --------
        >>> import specdyn as sd
        >>> rr = sd.random_response(sd.System(1.0, 0.4, 100.0), sd.PSD.white(1.0), load=[1.0])
        >>> rr.covariance_of([[1.0, 0.0, 0.0]]).round(12)  # u: G0 / (4 k c)
        array([[0.00625]])
        """
        E = self.problem.rows_of(outputs, "outputs")[:, : 3 * self.problem.n]
        return quadratic(self.info["z_covariance"], E)

    def transient(self, t: ArrayLike, u0: ArrayLike | None = None, v0: ArrayLike | None = None):
        """The non-stationary response to the input switched on at t = 0, from rest (the
        filter of a rational PSD too) or from deterministic initial conditions (they set
        the mean): ``P(t) = integral_0^t e^(A s) Q e^(A^T s) ds``, stepped exactly by Van
        Loan's matrix exponential. Rational PSDs on systems with a finite first-order form.

        Parameters
        ----------
        t : array_like (n_t,)
            Times (s), non-decreasing, ``>= 0``.
        u0, v0 : array_like (n_dof,), optional
            Initial displacement and velocity (zero by default).

        Returns
        -------
        TransientVariance
            Mean, variance and RMS of each output at `t`, and the state covariance.

        Raises
        ------
        ValueError
            If the PSD is tabulated or the system has non-rational memory terms, or `t` is
            not non-decreasing and ``>= 0``.

        References
        ----------
        C. F. Van Loan, "Computing integrals involving the matrix exponential", IEEE
        Trans. Autom. Control 23 (1978) 395-404.

        Examples
        --------
        From rest the variance grows from 0 to the stationary one:

        >>> import specdyn as sd
        >>> rr = sd.random_response(sd.System(1.0, 0.4, 100.0), sd.PSD.white(1.0), load=[1.0])
        >>> rr.transient([0.0, 1.0, 50.0]).variance["u"].round(8)
        array([[0.        ],
               [0.00198314],
               [0.00625   ]])
        """
        problem = self.problem
        if self.method != "lyapunov":
            raise ValueError(
                "the transient variance needs a rational PSD (white noise, Kanai-Tajimi) "
                "and a system with a finite first-order form (viscous, Maxwell, Hysteretic)"
            )
        times = check.as_finite_array(t, "t")
        if times.ndim != 1 or np.any(times < 0) or np.any(np.diff(times) < 0):
            raise ValueError("`t` must be 1-D, >= 0 and non-decreasing")
        n = problem.n
        x0 = kernels.initial_state(
            problem.system, check.initial_vector(u0, "u0", n), check.initial_vector(v0, "v0", n)
        )
        ss = self.info["state_space"]
        A, B, q = ss["A"], ss["B"], ss["q"]
        X0 = np.concatenate([x0, np.zeros(A.shape[0] - x0.size)])
        means, covariances = transient_moments(A, q * (B @ B.T), X0, times)
        C = problem.rows @ ss["C"]
        variance = np.einsum("ij,tjk,ik->ti", C, covariances, C)
        variance[:, ~self.info["finite_m0"]] = np.inf
        mean_rows = means @ C.T
        split = problem.split
        return TransientVariance(
            t=times,
            mean=split(mean_rows, leading=True),
            variance=split(variance, leading=True),
            rms=split(np.sqrt(variance + mean_rows**2), leading=True),
            covariance=covariances[:, : 2 * n, : 2 * n],
        )

    def __repr__(self) -> str:
        return (
            f"RandomResponse(method={self.method!r}, n_dof={self.problem.n}, "
            f"outputs={list(self.rms)})"
        )

    def _get(self, table: dict, name: str):
        if name not in table:
            raise ValueError(f"unknown output {name!r}; valid names are {', '.join(table)}")
        return table[name]


def random_response(
    system: System,
    psd: PSD,
    *,
    direction: ArrayLike | None = None,
    load: ArrayLike | None = None,
    storey_heights: ArrayLike | None = None,
    outputs: dict | None = None,
    rtol: float = 1e-10,
) -> RandomResponse:
    """The stationary response of `system` to a random input of one-sided PSD `psd`.

    A ground acceleration (``direction``: the load is ``-M r a_g``, the response relative,
    ``a_abs = a + r a_g``) or a force ``load * s(t)``. White noise and Kanai-Tajimi on a
    system with a finite first-order form are exact (Lyapunov equation); tabulated PSDs and
    non-rational memory terms are integrated over the exact FRF to `rtol`.

    Parameters
    ----------
    system : System
        The model (viscous damping, memory terms; not truncated).
    psd : PSD
        The input's one-sided PSD in Hz (SI units: (m/s^2)^2/Hz for a ground acceleration,
        N^2/Hz for a force's s).
    direction : array_like (n_dof,), optional
        The influence vector r of a ground acceleration (ones by default).
    load : array_like (n_dof,), optional
        A force pattern p instead: the load is ``p s(t)``.
    storey_heights : array_like (n_dof,), optional
        Storey heights: "drift" is ``(u_i - u_(i-1)) / h_i`` (``u_0 = 0``); without them
        ``h_i = 1`` (drift as a displacement).
    outputs : dict of str to array_like (k, 3 n_dof), optional
        Linear combinations ``E [u; v; a_abs]`` to report under their names.
    rtol : float, optional
        Relative accuracy of the quadrature (each entry, relative to its size).

    Returns
    -------
    RandomResponse
        "base_shear" is the sum of the inertial forces ``-r^T M a_abs`` for a ground
        acceleration (``= r^T (C v + K u)`` for a viscous system), the support reaction
        ``1^T (p s - M a)`` for a force.

    Raises
    ------
    ValueError
        On bad input, or when there is no stationary response (a rigid-body or undamped
        mode excited by the input).

    Examples
    --------
    >>> import specdyn as sd
    >>> system = sd.System(1.0, 0.4, 100.0)
    >>> rr = sd.random_response(system, sd.PSD.white(2.0), load=[1.0])
    >>> round(float(rr.rms["u"][0] ** 2), 6)  # G0 / (4 k c)
    0.0125
    """
    tolerance = check.number(rtol, "rtol", low=1e-14, high=1e-3)
    problem = build_problem(system, psd, direction, load, storey_heights, outputs)
    if psd.rational and system.rational:
        method, info = "lyapunov", lyapunov_moments(problem)
    else:
        method, info = "quadrature", quadrature_moments(problem, tolerance)
    m0, m1, m2, m4 = info.pop("moments")
    with np.errstate(divide="ignore", invalid="ignore"):
        rate = np.sqrt(m2 / m0) / (2 * np.pi)
        peaks = np.sqrt(m4 / m2) / (2 * np.pi)
        delta = np.sqrt(np.clip(1 - m1**2 / (m0 * m2), 0.0, 1.0))
        epsilon = np.sqrt(np.clip(1 - m2**2 / (m0 * m4), 0.0, 1.0))
    # a finite m1 over an infinite m2: the limit delta = 1 (epsilon likewise)
    delta = np.where(np.isinf(m2) & np.isfinite(m1) & np.isfinite(m0), 1.0, delta)
    delta = np.where(np.isinf(m2) & np.isinf(m1), np.nan, delta)
    epsilon = np.where(np.isinf(m4) & np.isfinite(m2), 1.0, epsilon)
    rms = np.sqrt(m0)
    for array in (m0, m1, m2, m4, rms, rate, peaks, delta, epsilon):
        array.setflags(write=False)
    split = problem.split
    n = problem.n
    covariance = info["z_covariance"][: 2 * n, : 2 * n].copy()
    covariance.setflags(write=False)
    return RandomResponse(
        rms=split(rms),
        variance=split(m0),
        moments={
            name: Moments(*(split(m)[name] for m in (m0, m1, m2, m4))) for name, *_ in problem.names
        },
        crossing_rate=split(rate),
        peak_rate=split(peaks),
        bandwidth=split(delta),
        spectral_width=split(epsilon),
        covariance=covariance,
        method=method,
        info=info,
        problem=problem,
    )
