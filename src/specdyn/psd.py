"""Power spectral densities of a scalar stationary input: one-sided, in Hz.

A `PSD` is ``G(f)``, ``f >= 0`` in Hz, with ``variance = integral_0^inf G(f) df``: the
engineer's and Nastran's convention (g^2/Hz for an acceleration, N^2/Hz for a force). The
two-sided density in rad/s is ``S(omega) = G(omega / 2 pi) / (4 pi)``, with ``variance =
integral_-inf^inf S(omega) d omega``. Values are kept in SI units: (m/s^2)^2/Hz for an
acceleration (1 g = 9.80665 m/s^2 exactly, so 1 g^2/Hz = 96.17038... (m/s^2)^2/Hz), N^2/Hz
for a force.

Three kinds:

- a table of (f, G), read log-log between points (straight lines on a log-log plot, as
  Nastran's and test specifications' tables are) and zero outside the table;
- white noise ``G(f) = G0``, over all f or up to `f_max`;
- Kanai-Tajimi ground acceleration, a white noise G0 through the soil filter.

White noise (without `f_max`) and Kanai-Tajimi are *rational*: white noise of one-sided
level G0 through a linear filter ``x' = A x + B w``, ``y = C x + D w``, whose covariance
solves a Lyapunov equation with intensity ``G0 / 2`` (``E[w(t) w(t + s)] = (G0 / 2)
delta(s)``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from specdyn import _validation as check

#: Standard gravity (m/s^2), exact by definition (CGPM 1901).
G_STANDARD = 9.80665
#: Units of a PSD and their factor to SI ((m/s^2)^2/Hz, m^2/Hz or N^2/Hz).
UNITS = {
    "si": 1.0,
    "(m/s^2)^2/Hz": 1.0,
    "g^2/Hz": G_STANDARD**2,
    "(cm/s^2)^2/Hz": 1e-4,
    "(mm/s^2)^2/Hz": 1e-6,
    "m^2/Hz": 1.0,
    "N^2/Hz": 1.0,
    "kN^2/Hz": 1e6,
}


@dataclass(frozen=True)
class Filter:
    """White noise of one-sided level `level` through ``x' = A x + B w``, ``y = C x + D w``
    (B (k, 1), C (1, k), D (1, 1)): the state space of a rational PSD."""

    A: NDArray[np.float64]
    B: NDArray[np.float64]
    C: NDArray[np.float64]
    D: NDArray[np.float64]
    level: float

    def gain(self, omega: NDArray[np.float64]) -> NDArray[np.complex128]:
        """The filter's transfer at ``s = i omega`` (k,)."""
        out = np.full(omega.shape, self.D[0, 0], dtype=complex)
        k = self.A.shape[0]
        if k:
            D = 1j * omega[:, None, None] * np.eye(k) - self.A
            x = np.linalg.solve(D, np.broadcast_to(self.B, (omega.size, k, 1)))[..., 0]
            out += x @ self.C[0]
        return out


class PSD:
    """A one-sided power spectral density ``G(f)`` in Hz of a scalar input.

    ``variance = integral_0^inf G(f) df``. A table is read log-log between its points
    (``G = G_i (f / f_i)^b`` on each interval); an interval with a zero value at an end, or
    starting at ``f = 0``, is read linearly; ``G = 0`` below the first and above the last
    point.

    Parameters
    ----------
    f_hz : array_like (k,)
        Frequencies in Hz, increasing, ``>= 0``, at least two.
    G : array_like (k,)
        Values, ``>= 0``, in `units`.
    units : str, optional
        The unit of `G`: one of `UNITS` (``"g^2/Hz"``, ``"(m/s^2)^2/Hz"``,
        ``"(cm/s^2)^2/Hz"``, ``"N^2/Hz"``, ...). Default ``"si"``: already in SI
        ((m/s^2)^2/Hz for an acceleration, N^2/Hz for a force). Values are kept in SI.

    Attributes
    ----------
    f : ndarray (k,)
        The table's frequencies (Hz); for white noise and Kanai-Tajimi, see `band`.
    G : ndarray (k,)
        The table's values in SI units.
    units : str
        The unit the values were given in.
    band : tuple of float
        ``(f_low, f_high)``, where G may be non-zero (``f_high`` may be inf).
    filter : Filter or None
        The state space of a rational PSD (white noise without `f_max`, Kanai-Tajimi).

    Raises
    ------
    ValueError
        If the frequencies are not increasing or negative, a value is negative, NaN or inf,
        the sizes differ, or the unit is unknown.

    Examples
    --------
    >>> import specdyn as sd
    >>> psd = sd.PSD([20.0, 80.0, 350.0, 2000.0], [0.01, 0.04, 0.04, 0.007], units="g^2/Hz")
    >>> round(psd.rms / sd.psd.G_STANDARD, 3)  # NAVMAT P-9492: 6.06 g rms
    6.058
    """

    #: Kanai-Tajimi's soil frequency (rad/s); None for other kinds of PSD.
    omega_g: float | None = None
    #: Kanai-Tajimi's soil damping ratio; None for other kinds of PSD.
    zeta_g: float | None = None

    def __init__(self, f_hz: ArrayLike, G: ArrayLike, units: str = "si") -> None:
        f = check.as_finite_array(f_hz, "f_hz", copy=True)
        values = check.as_finite_array(G, "G", copy=True)
        if f.ndim != 1 or f.size < 2:
            raise ValueError(f"`f_hz` must be 1-D with at least two values; got shape {f.shape}")
        if values.shape != f.shape:
            raise ValueError(f"`G` has shape {values.shape}; expected {f.shape} from `f_hz`")
        if f[0] < 0 or np.any(np.diff(f) <= 0):
            raise ValueError("`f_hz` must be increasing and >= 0")
        if np.any(values < 0):
            raise ValueError("`G` must be >= 0")
        values *= _unit_factor(units)
        for array in (f, values):
            array.setflags(write=False)
        self.f, self.G, self.units = f, values, units
        self.band = (float(f[0]), float(f[-1]))
        self.filter: Filter | None = None
        self.kind = "table"

    @classmethod
    def white(cls, G0: float, f_max: float | None = None, units: str = "si") -> PSD:
        """White noise: ``G(f) = G0`` for ``0 <= f <= f_max`` (all f without `f_max`).

        Parameters
        ----------
        G0 : float
            The one-sided level in `units` per Hz, ``>= 0``.
        f_max : float, optional
            The highest frequency (Hz), ``> 0``; None: ideal white noise (rational, exact
            by the Lyapunov equation; an acceleration or velocity driven directly by it has
            infinite variance).
        units : str, optional
            As for `PSD`.

        Returns
        -------
        PSD

        Examples
        --------
        >>> import specdyn as sd
        >>> sd.PSD.white(2.0, f_max=50.0).variance
        100.0
        """
        level = check.number(G0, "G0", low=0.0) * _unit_factor(units)
        if f_max is not None:
            top = check.number(f_max, "f_max", low=0.0, low_open=True)
            psd = cls([0.0, top], [level, level])
            psd.units, psd.kind = units, "white"
            return psd
        psd = cls.__new__(cls)
        psd.f = np.array([0.0, np.inf])
        psd.G = np.array([level, level])
        for array in (psd.f, psd.G):
            array.setflags(write=False)
        psd.units, psd.band, psd.kind = units, (0.0, np.inf), "white"
        psd.filter = Filter(
            np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.ones((1, 1)), level
        )
        return psd

    @classmethod
    def kanai_tajimi(cls, G0: float, omega_g: float, zeta_g: float, units: str = "si") -> PSD:
        """The Kanai-Tajimi ground acceleration PSD.

        ``G(f) = G0 (omega_g^4 + 4 zeta_g^2 omega_g^2 omega^2) / ((omega_g^2 - omega^2)^2 +
        4 zeta_g^2 omega_g^2 omega^2)``, ``omega = 2 pi f``: one-sided in Hz, with ``G(0) =
        G0``, the one-sided level (per Hz) of the bedrock white noise. (A text's two-sided
        level S0 per rad/s is ``G0 / (4 pi)``.) The ground acceleration is the absolute
        acceleration of the soil oscillator ``x'' + 2 zeta_g omega_g x' + omega_g^2 x = -w``:
        ``a_g = -(2 zeta_g omega_g x' + omega_g^2 x)``; its variance is ``G0 omega_g (1 + 4
        zeta_g^2) / (8 zeta_g)``.

        Parameters
        ----------
        G0 : float
            Bedrock white-noise level, one-sided per Hz, in `units`, ``>= 0``.
        omega_g : float
            Soil frequency (rad/s), ``> 0``.
        zeta_g : float
            Soil damping ratio, ``> 0``.
        units : str, optional
            As for `PSD`.

        Returns
        -------
        PSD

        Examples
        --------
        >>> import specdyn as sd
        >>> psd = sd.PSD.kanai_tajimi(0.01, omega_g=15.6, zeta_g=0.6)
        >>> round(float(psd([0.0])[0]), 6)
        0.01
        """
        level = check.number(G0, "G0", low=0.0) * _unit_factor(units)
        wg = check.number(omega_g, "omega_g", low=0.0, low_open=True)
        zg = check.number(zeta_g, "zeta_g", low=0.0, low_open=True)
        psd = cls.__new__(cls)
        psd.f = np.array([0.0, np.inf])
        psd.G = np.array([level, 0.0])
        for array in (psd.f, psd.G):
            array.setflags(write=False)
        psd.units, psd.band, psd.kind = units, (0.0, np.inf), "kanai-tajimi"
        A = np.array([[0.0, 1.0], [-(wg**2), -2 * zg * wg]])
        B = np.array([[0.0], [-1.0]])
        C = np.array([[-(wg**2), -2 * zg * wg]])
        psd.filter = Filter(A, B, C, np.zeros((1, 1)), level)
        psd.omega_g, psd.zeta_g = wg, zg
        return psd

    @property
    def rational(self) -> bool:
        """Whether the PSD is white noise through a finite linear filter (`filter`).

        Examples
        --------
        >>> import specdyn as sd
        >>> sd.PSD.kanai_tajimi(0.01, omega_g=15.6, zeta_g=0.6).rational
        True
        >>> sd.PSD([1.0, 10.0], [0.01, 0.01]).rational  # a table
        False
        """
        return self.filter is not None

    def __call__(self, f_hz: ArrayLike) -> NDArray[np.float64]:
        """G at the frequencies `f_hz` (Hz), in SI units.

        Parameters
        ----------
        f_hz : array_like
            Frequencies (Hz), ``>= 0``.

        Returns
        -------
        ndarray, the shape of `f_hz`
        """
        f = check.as_finite_array(f_hz, "f_hz")
        if np.any(f < 0):
            raise ValueError("`f_hz` must be >= 0 (a one-sided PSD)")
        if self.filter is not None:
            gain = self.filter.gain(2 * np.pi * np.ravel(f))
            return (self.filter.level * np.abs(gain) ** 2).reshape(f.shape)
        return _table_values(self.f, self.G, f)

    @property
    def variance(self) -> float:
        """``integral_0^inf G(f) df`` (SI): exact for the table's log-log reading, by the
        Lyapunov equation of the filter for a rational PSD (inf for ideal white noise).

        Examples
        --------
        Band-limited white noise, 0.02 (m/s^2)^2/Hz up to 10 Hz; Kanai-Tajimi against its
        closed form ``G0 omega_g (1 + 4 zeta_g^2) / (8 zeta_g)``:

        >>> import specdyn as sd
        >>> round(sd.PSD.white(0.02, f_max=10.0).variance, 12)
        0.2
        >>> round(sd.PSD.kanai_tajimi(0.01, omega_g=15.6, zeta_g=0.6).variance, 12)
        0.0793
        """
        if self.filter is not None:
            flt = self.filter
            if np.any(flt.D):
                return float(np.inf) if flt.level > 0 else 0.0
            P = scipy.linalg.solve_continuous_lyapunov(flt.A, -flt.level / 2 * flt.B @ flt.B.T)
            return float((flt.C @ P @ flt.C.T)[0, 0])
        return float(np.sum(segment_integrals(self.f, self.G)))

    @property
    def rms(self) -> float:
        """``sqrt(variance)`` (SI).

        Examples
        --------
        >>> import specdyn as sd
        >>> round(sd.PSD.white(0.04, f_max=25.0).rms, 12)  # sqrt(0.04 * 25)
        1.0
        """
        return float(np.sqrt(self.variance))

    def plot(self, ax=None):
        """Draw G against f on log-log axes (matplotlib).

        Parameters
        ----------
        ax : matplotlib Axes, optional
            Where to draw; a new figure by default.

        Returns
        -------
        matplotlib.figure.Figure
            The figure drawn on.

        Examples
        --------
        >>> import matplotlib.pyplot as plt, specdyn as sd
        >>> fig = sd.PSD.kanai_tajimi(0.01, omega_g=15.6, zeta_g=0.6).plot()
        >>> fig.axes[0].get_ylabel()
        'G [si]'
        >>> plt.close(fig)
        """
        import matplotlib.pyplot as plt

        if ax is None:
            fig, ax = plt.subplots(figsize=(6, 4))
        else:
            fig = ax.figure
        low, high = self.band
        low = max(low, 1e-2 if not np.isfinite(high) else high * 1e-3)
        high = high if np.isfinite(high) else 100.0
        f = np.geomspace(low, high, 400)
        ax.loglog(f, self(f) / _unit_factor(self.units))
        ax.set_xlabel("f [Hz]")
        ax.set_ylabel(f"G [{self.units}]")
        ax.grid(True, which="both", alpha=0.3)
        return fig

    def __repr__(self) -> str:
        low, high = self.band
        return f"PSD(kind={self.kind!r}, band=({low:g}, {high:g}) Hz, units={self.units!r})"


def _unit_factor(units: str) -> float:
    if not isinstance(units, str) or units not in UNITS:
        raise ValueError(
            f"unknown `units` {units!r}; valid values are {', '.join(map(repr, UNITS))}"
        )
    return UNITS[units]


def _loglog(f1, f2, g1, g2):
    """Whether each interval is read log-log (positive ends, f1 > 0)."""
    return (f1 > 0) & (g1 > 0) & (g2 > 0)


def _table_values(f, G, x):
    """The table read log-log (linear where `_loglog` is False) at x; 0 outside."""
    out = np.zeros(x.shape)
    inside = (x >= f[0]) & (x <= f[-1])
    xi = x[inside]
    k = np.clip(np.searchsorted(f, xi, side="right") - 1, 0, f.size - 2)
    f1, f2, g1, g2 = f[k], f[k + 1], G[k], G[k + 1]
    logs = _loglog(f1, f2, g1, g2)
    with np.errstate(divide="ignore", invalid="ignore"):
        exponent = np.log(np.where(logs, g2 / np.where(logs, g1, 1.0), 1.0)) / np.log(
            np.where(logs, f2 / np.where(logs, f1, 1.0), 2.0)
        )
        power = g1 * np.exp(exponent * np.log(np.where(logs, xi / np.where(logs, f1, 1.0), 1.0)))
    linear = g1 + (g2 - g1) * (xi - f1) / (f2 - f1)
    out[inside] = np.where(logs, power, linear)
    return out


def segment_integrals(f, G):
    """``integral G df`` over each interval of the table, exact for its reading."""
    f1, f2, g1, g2 = f[:-1], f[1:], G[:-1], G[1:]
    logs = _loglog(f1, f2, g1, g2)
    safe_f1 = np.where(logs, f1, 1.0)
    span = np.log(np.where(logs, f2, 2.0) / safe_f1)
    b = np.log(np.where(logs, g2, 2.0) / np.where(logs, g1, 1.0)) / span
    c = (b + 1) * span
    # integral of g1 (f / f1)^b from f1 to f2 = g1 f1 (exp((b + 1) L) - 1) / (b + 1)
    ratio = np.where(np.abs(c) > 1e-12, np.expm1(c) / np.where(c == 0, 1.0, c), 1.0 + c / 2)
    power = g1 * safe_f1 * span * ratio
    linear = 0.5 * (g1 + g2) * (f2 - f1)
    return np.where(logs, power, linear)


def read_psd_csv(path, units: str = "si") -> PSD:
    """A tabulated PSD from a CSV file: two columns, f [Hz] and G (in `units`); a header
    line, ``#`` comments and blank lines are passed over.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    units : str, optional
        The unit of G (as for `PSD`).

    Returns
    -------
    PSD
        The table, read log-log between its points.

    Raises
    ------
    ValueError
        Naming the file and the line, if it cannot be read as such a table.

    Examples
    --------
    >>> import pathlib, tempfile, specdyn as sd
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "psd.csv"
    >>> rows = ["f [Hz], G [g^2/Hz]", "20, 0.01", "80, 0.04", "350, 0.04", "2000, 0.007"]
    >>> _ = path.write_text("\\n".join(rows))
    >>> psd = sd.psd.read_psd_csv(path, units="g^2/Hz")
    >>> psd.f.tolist(), round(psd.rms / sd.psd.G_STANDARD, 3)
    ([20.0, 80.0, 350.0, 2000.0], 6.058)
    """
    from pathlib import Path

    file = Path(path)
    name = str(file)
    if not file.is_file():
        raise ValueError(f"{name}: PSD file not found")
    try:
        text = file.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"{name}: cannot read it: {exc}") from None
    rows: list[list[float]] = []
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        cells = [c for c in stripped.replace(";", ",").replace("\t", ",").split(",")]
        if len(cells) == 1:
            cells = stripped.split()
        try:
            values = [float(c) for c in cells]
        except ValueError:
            if not rows:  # a header line
                continue
            raise ValueError(f"{name}: line {number}: not two numbers: {stripped[:60]!r}") from None
        if len(values) != 2:
            raise ValueError(
                f"{name}: line {number}: expected two columns (f [Hz], G); got {len(values)}"
            )
        rows.append(values)
    if len(rows) < 2:
        raise ValueError(f"{name}: a PSD table needs at least two rows of f [Hz], G")
    table = np.array(rows)
    try:
        return PSD(table[:, 0], table[:, 1], units=units)
    except ValueError as exc:
        raise ValueError(f"{name}: {exc}") from None


def psd_from_text(text: str, units: str = "si") -> PSD:
    """A PSD from the command line's words (`specdyn random --psd`):
    ``white:G0=..[,f_max=..]`` (`PSD.white`), ``kanai-tajimi:G0=..,omega_g=..,zeta_g=..``
    (`PSD.kanai_tajimi`), or the name of a CSV table (`read_psd_csv`).

    Parameters
    ----------
    text : str
        The description.
    units : str
        The unit of G (``"si"``, ``"g^2/Hz"``, ...).

    Returns
    -------
    PSD
        The spectrum described.

    Raises
    ------
    ValueError
        If a ``white:`` or ``kanai-tajimi:`` description has a key that is not the kind's,
        a value that is not a number, or lacks a key it needs (the message starts with
        ``psd 'TEXT':``); as `read_psd_csv` and the PSD's constructors raise.

    Examples
    --------
    >>> psd = psd_from_text("white:G0=0.02,f_max=10")
    >>> psd([5.0, 20.0])
    array([0.02, 0.  ])
    """
    from pathlib import Path

    kinds: dict = {
        "white": (PSD.white, {"G0"}, {"f_max"}),
        "kanai-tajimi": (PSD.kanai_tajimi, {"G0", "omega_g", "zeta_g"}, set()),
    }
    kind, colon, rest = text.partition(":")
    if not colon or kind not in kinds:
        return read_psd_csv(Path(text), units=units)
    make, needed, optional = kinds[kind]
    values = {}
    for item in filter(None, (part.strip() for part in rest.split(","))):
        key, equals, value = item.partition("=")
        if not equals or key not in needed | optional:
            keys = ", ".join(sorted(needed | optional))
            raise ValueError(f"psd {text!r}: expected KEY=VALUE with KEY among {keys}")
        try:
            values[key] = float(value)
        except ValueError:
            raise ValueError(f"psd {text!r}: {key}={value!r} is not a number") from None
    if not needed <= set(values):
        raise ValueError(f"psd {text!r}: give {', '.join(sorted(needed - set(values)))}")
    return make(**values, units=units)
