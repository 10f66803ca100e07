"""Design (code) response spectra: ASCE 7-22, EN 1998-1 (Eurocode 8), and tabulated ones.

Every spectrum gives the spectral (pseudo-)acceleration ``Sa(T)`` in m/s^2 (``units="g"``
for fractions of g = 9.80665 m/s^2) at natural periods ``T`` in seconds, for the damping
ratio it was made for.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from specdyn import _validation as check

#: Standard gravity (m/s^2): ASCE 7 gives SDS and SD1 in g.
G = 9.80665
#: The units `DesignSpectrum.sa` returns.
UNITS = ("m/s2", "g")

#: EN 1998-1 Tables 3.2 (type 1) and 3.3 (type 2): ground type -> (S, TB, TC, TD).
EC8_PARAMETERS = {
    1: {
        "A": (1.0, 0.15, 0.4, 2.0),
        "B": (1.2, 0.15, 0.5, 2.0),
        "C": (1.15, 0.20, 0.6, 2.0),
        "D": (1.35, 0.20, 0.8, 2.0),
        "E": (1.4, 0.15, 0.5, 2.0),
    },
    2: {
        "A": (1.0, 0.05, 0.25, 1.2),
        "B": (1.35, 0.05, 0.25, 1.2),
        "C": (1.5, 0.10, 0.25, 1.2),
        "D": (1.8, 0.10, 0.30, 1.2),
        "E": (1.6, 0.05, 0.25, 1.2),
    },
}


#: Each code's parameters: (required, optional).
CODE_PARAMETERS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "asce7": (("SDS", "SD1", "TL"), ()),
    "ec8": (("ag", "ground", "type"), ("damping", "importance")),
    "table": (("periods", "sa"), ("units", "damping")),
}


@dataclass(frozen=True, repr=False)
class DesignSpectrum:
    """A design spectrum: ``Sa(T)`` in m/s^2 at natural periods T (s).

    Made by `design_spectrum`; the shape is one of the codes' (``"asce7"``, ``"ec8"``) or a
    table (``"table"``).

    Attributes
    ----------
    code : str
        ``"asce7"``, ``"ec8"`` or ``"table"``.
    parameters : mapping
        The parameters it was made from (SDS, SD1 in g for ASCE 7; ag in m/s^2 for EC8;
        and the derived corner periods in s): read-only, a view of the spectrum's own copy
        (arrays in it are read-only too).
    damping : float
        The damping ratio the spectrum is for (0.05 for ASCE 7 and a table unless given).
    zpa : float
        The rigid (zero-period) acceleration in m/s^2: ``Sa(0)`` of a code spectrum, the
        value at the shortest period of a table.

    Examples
    --------
    ASCE 7's spectrum starts at 0.4 SDS:

    >>> import specdyn as sd
    >>> spectrum = sd.design_spectrum("asce7", SDS=1.0, SD1=0.6, TL=8.0)
    >>> spectrum.code, round(spectrum.zpa / 9.80665, 12), spectrum.parameters["TS"]
    ('asce7', 0.4, 0.6)
    """

    code: str
    parameters: Mapping[str, Any] = field(default_factory=dict)
    damping: float = 0.05
    zpa: float = 0.0

    def __post_init__(self) -> None:
        own = {}
        for key, value in dict(self.parameters).items():
            if isinstance(value, np.ndarray):
                value = np.array(value)
                value.setflags(write=False)
            own[key] = value
        object.__setattr__(self, "parameters", MappingProxyType(own))

    def __reduce__(self):  # a mapping proxy does not pickle: rebuild from a plain copy
        return (type(self), (self.code, dict(self.parameters), self.damping, self.zpa))

    def sa(self, periods: ArrayLike, units: str = "m/s2") -> NDArray[np.float64]:
        """The spectral acceleration at `periods`.

        Parameters
        ----------
        periods : array_like
            Natural periods in s, non-negative (within the table for a table).
        units : {"m/s2", "g"}
            m/s^2 (default) or fractions of g = 9.80665 m/s^2.

        Returns
        -------
        ndarray
            Sa, the shape of `periods`.

        Raises
        ------
        ValueError
            For a negative or non-finite period, a period outside a table, or other units.

        Examples
        --------
        >>> import specdyn as sd
        >>> spectrum = sd.design_spectrum("asce7", SDS=1.0, SD1=0.6, TL=8.0)
        >>> spectrum.sa([0.0, 0.3, 1.2], units="g").tolist()
        [0.4, 1.0, 0.5]
        """
        check.check_choice(units, "units", UNITS)
        T = check.as_finite_array(periods, "periods")
        if np.any(T < 0):
            raise ValueError("`periods` must be non-negative (seconds)")
        values = self._sa(T)
        return values / G if units == "g" else values

    def _sa(self, T: NDArray[np.float64]) -> NDArray[np.float64]:
        p = self.parameters
        if self.code == "asce7":
            SDS, SD1, T0, TS, TL = (p[k] for k in ("SDS", "SD1", "T0", "TS", "TL"))
            with np.errstate(divide="ignore"):
                sa = np.select(
                    [T < T0, T <= TS, T <= TL],
                    [SDS * (0.4 + 0.6 * T / T0), np.full_like(T, SDS), SD1 / T],
                    SD1 * TL / T**2,
                )
            return G * sa
        if self.code == "ec8":
            ag, S, TB, TC, TD, eta = (p[k] for k in ("ag_design", "S", "TB", "TC", "TD", "eta"))
            with np.errstate(divide="ignore"):
                return (
                    ag
                    * S
                    * np.select(
                        [T <= TB, T <= TC, T <= TD],
                        [
                            1 + T / TB * (2.5 * eta - 1),
                            np.full_like(T, 2.5 * eta),
                            2.5 * eta * TC / T,
                        ],
                        2.5 * eta * TC * TD / T**2,
                    )
                )
        table_T, table_sa = p["periods"], p["sa"]
        if np.any(T < table_T[0]) or np.any(T > table_T[-1]):
            raise ValueError(
                f"`periods` must lie within the table, {table_T[0]:.6g} to {table_T[-1]:.6g} s; "
                f"got {T.min():.6g} to {T.max():.6g} s"
            )
        return np.interp(T, table_T, table_sa)

    def plot(self, periods: ArrayLike | None = None, units: str = "g", ax=None):
        """Plot Sa against T (matplotlib, imported here).

        Parameters
        ----------
        periods : array_like, optional
            Periods to draw at (s); by default 0 to 4 s (the table's range for a table).
        units : {"g", "m/s2"}
            The unit of the ordinate.
        ax : matplotlib axes, optional
            Axes to draw on (a new figure by default).

        Returns
        -------
        matplotlib.figure.Figure
            The figure drawn on.

        Examples
        --------
        >>> import matplotlib.pyplot as plt, specdyn as sd
        >>> fig = sd.design_spectrum("asce7", SDS=1.0, SD1=0.6, TL=8.0).plot()
        >>> fig.axes[0].get_ylabel(), fig.axes[0].lines[0].get_label()
        ('Sa [g]', 'ASCE 7-22: SDS = 1 g, SD1 = 0.6 g')
        >>> plt.close(fig)
        """
        from specdyn.plotting import _pyplot

        plt = _pyplot()
        if periods is None:
            if self.code == "table":
                low, high = self.parameters["periods"][[0, -1]]
            else:
                low, high = 0.0, max(4.0, 1.5 * self.parameters.get("TD", 0.0))
            periods = np.linspace(low, high, 801)
        T = np.asarray(periods, dtype=float)
        if ax is None:
            fig, ax = plt.subplots(figsize=(7, 4.5))
        else:
            fig = ax.figure
        ax.plot(T, self.sa(T, units=units), label=self._label())
        ax.set_xlabel("period T [s]")
        ax.set_ylabel(f"Sa [{'g' if units == 'g' else 'm/s²'}]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
        fig.tight_layout()
        return fig

    def _label(self) -> str:
        """The legend's name of the spectrum (its code and what sets its level)."""
        p = self.parameters
        if self.code == "asce7":
            return f"ASCE 7-22: SDS = {p['SDS']:g} g, SD1 = {p['SD1']:g} g"
        if self.code == "ec8":
            return (
                f"EN 1998-1 type {p['type']}, ground {p['ground']}: ag = {p['ag']:g} m/s², "
                f"{100 * self.damping:g} %"
            )
        return f"table of {p['periods'].size} points"

    def __repr__(self) -> str:
        p = self.parameters
        if self.code == "asce7":
            inner = f"SDS={p['SDS']:g} g, SD1={p['SD1']:g} g, TL={p['TL']:g} s"
        elif self.code == "ec8":
            inner = (
                f"ag={p['ag']:g} m/s^2, ground={p['ground']}, type={p['type']}, "
                f"damping={self.damping:g}, importance={p['importance']:g}"
            )
        else:
            inner = (
                f"{p['periods'].size} points from {p['periods'][0]:g} to "
                f"{p['periods'][-1]:g} s, linear in T"
            )
        return f"DesignSpectrum({self.code}: {inner}; Sa in m/s^2)"


def design_spectrum(code: str, **parameters) -> DesignSpectrum:
    """A design response spectrum: ASCE 7-22, EN 1998-1 (Eurocode 8), or a table.

    Parameters
    ----------
    code : {"asce7", "ec8", "table"}
        Which spectrum.
    **parameters
        For ``"asce7"`` (ASCE 7-22 §11.4.6): ``SDS``, ``SD1`` (g, positive, at most 5:
        a larger value is taken for m/s^2 given by mistake and refused), ``TL`` (s,
        positive, at least ``SD1 / SDS``). For ``"ec8"`` (EN 1998-1 §3.2.2.2, horizontal
        elastic spectrum): ``ag`` (the reference peak ground acceleration agR on ground A,
        m/s^2), ``ground`` ("A" to "E"), ``type`` (1 or 2), ``damping`` (ratio in
        [0, 1], default 0.05; 5 is refused: give 0.05 for 5 %), ``importance`` (gamma_I,
        default 1.0; the design ag is gamma_I agR). For ``"table"``: ``periods`` (s,
        increasing, non-negative), ``sa`` (same length, non-negative), ``units`` ("m/s2"
        or "g", the table's; default "m/s2"), ``damping`` (ratio in [0, 1], default
        0.05).

    Returns
    -------
    DesignSpectrum
        ``.sa(periods)`` in m/s^2 (``units="g"`` for g).

    Raises
    ------
    ValueError
        For an unknown code or a bad parameter value (named).
    TypeError
        For a parameter the code does not take, or one it needs that is missing.

    Notes
    -----
    ASCE 7-22 §11.4.6, with ``T0 = 0.2 SD1 / SDS`` and ``TS = SD1 / SDS``:
    ``Sa = SDS (0.4 + 0.6 T / T0)`` for T < T0, ``SDS`` up to TS, ``SD1 / T`` up to TL
    and ``SD1 TL / T^2`` beyond (SDS, SD1 in g; Sa is returned times g).

    EN 1998-1 §3.2.2.2 (eqs. 3.2-3.5) with S, TB, TC, TD from Table 3.2 (type 1) or 3.3
    (type 2), and ``eta = sqrt(10 / (5 + xi)) >= 0.55`` (xi in %):
    ``Se = ag S (1 + T / TB (2.5 eta - 1))`` up to TB, ``ag S eta 2.5`` up to TC,
    ``ag S eta 2.5 TC / T`` up to TD, ``ag S eta 2.5 TC TD / T^2`` beyond (the code stops at
    4 s and refers to its Annex A for longer periods; the last branch is continued).

    A table is interpolated linearly in T between its points, and periods outside it are
    refused; its `zpa` (the rigid acceleration a response-spectrum analysis uses for the
    missing mass) is its value at the shortest period: start the table at T = 0 or at a
    period short enough to be rigid.

    Examples
    --------
    >>> import specdyn as sd
    >>> ec8 = sd.design_spectrum("ec8", ag=3.0, ground="B", type=1)
    >>> round(float(ec8.sa(0.3)), 6)  # ag S 2.5 on the plateau
    9.0
    """
    if code not in CODE_PARAMETERS:
        raise ValueError(f"`code` must be one of 'asce7', 'ec8', 'table'; got {code!r}")
    required, optional = CODE_PARAMETERS[code]
    unknown = sorted(set(parameters) - set(required) - set(optional))
    missing = [name for name in required if name not in parameters]
    if unknown or missing:
        problem = (
            f"got unexpected parameter(s) {', '.join(map(repr, unknown))}"
            if unknown
            else f"needs {', '.join(map(repr, missing))}"
        )
        takes = ", ".join(required + tuple(f"{name} (optional)" for name in optional))
        raise TypeError(f"design_spectrum({code!r}) {problem}; it takes {takes}")
    if code == "asce7":
        return _asce7(**parameters)
    if code == "ec8":
        return _ec8(**parameters)
    return _table(**parameters)


def _positive(value, name: str) -> float:
    return check.number(value, name, low=0.0, low_open=True)


def _damping_ratio(value) -> float:
    """A damping ratio (fraction of critical) in [0, 1]: 5 is refused as 5 % typed."""
    xi = check.number(value, "damping", low=0.0)
    try:
        check.damping_ratios(xi, "damping")
    except ValueError as exc:  # no over-critical spectra: drop the `overdamped` hint
        raise ValueError(str(exc).split(" (or overdamped")[0]) from None
    return xi


#: SDS or SD1 above this (in g) is taken for a value in m/s^2 and refused (1 g typed in
#: m/s^2 is 9.8; the largest mapped ASCE 7 design values are a few g).
ASCE7_LARGEST = 5.0


def _asce7(*, SDS: float, SD1: float, TL: float) -> DesignSpectrum:
    SDS, SD1, TL = _positive(SDS, "SDS"), _positive(SD1, "SD1"), _positive(TL, "TL")
    for name, value in (("SDS", SDS), ("SD1", SD1)):
        if value > ASCE7_LARGEST:
            raise ValueError(
                f"`{name}` is in g; got {value:g} -- did you give m/s^2? (divide by "
                f"g = {G} m/s^2; values above {ASCE7_LARGEST:g} g are refused)"
            )
    TS = SD1 / SDS
    if TL < TS:
        raise ValueError(f"`TL` must be at least TS = SD1 / SDS = {TS:.6g} s; got {TL!r}")
    parameters = {"SDS": SDS, "SD1": SD1, "TL": TL, "T0": 0.2 * TS, "TS": TS}
    return DesignSpectrum("asce7", parameters, 0.05, 0.4 * SDS * G)


def _ec8(
    *, ag: float, ground: str, type: int, damping: float = 0.05, importance: float = 1.0
) -> DesignSpectrum:
    agR = _positive(ag, "ag")
    gamma = _positive(importance, "importance")
    if isinstance(type, bool) or type not in EC8_PARAMETERS:
        raise ValueError(f"`type` must be 1 or 2; got {type!r}")
    table = EC8_PARAMETERS[type]
    if not isinstance(ground, str) or ground.upper() not in table:
        raise ValueError(f"`ground` must be one of 'A', 'B', 'C', 'D', 'E'; got {ground!r}")
    xi = _damping_ratio(damping)
    S, TB, TC, TD = table[ground.upper()]
    eta = max(np.sqrt(10.0 / (5.0 + 100.0 * xi)), 0.55)
    parameters = {
        "ag": agR,
        "ground": ground.upper(),
        "type": type,
        "importance": gamma,
        "ag_design": gamma * agR,
        "S": S,
        "TB": TB,
        "TC": TC,
        "TD": TD,
        "eta": float(eta),
    }
    return DesignSpectrum("ec8", parameters, xi, gamma * agR * S)


def _table(*, periods: ArrayLike, sa: ArrayLike, units: str = "m/s2", damping: float = 0.05):
    T = check.as_finite_array(periods, "periods", copy=True)
    values = check.as_finite_array(sa, "sa", copy=True)
    if T.ndim != 1 or T.size < 2 or values.shape != T.shape:
        raise ValueError(
            f"`periods` and `sa` must be 1-D of the same length, at least 2; got {T.shape} "
            f"and {values.shape}"
        )
    if T[0] < 0 or np.any(np.diff(T) <= 0):
        raise ValueError("`periods` must be non-negative and increasing")
    if np.any(values < 0):
        raise ValueError("`sa` must be non-negative")
    check.check_choice(units, "units", UNITS)
    xi = _damping_ratio(damping)
    if units == "g":
        values *= G
    for array in (T, values):
        array.setflags(write=False)
    return DesignSpectrum("table", {"periods": T, "sa": values}, xi, float(values[0]))


def spectrum_from_text(text: str) -> DesignSpectrum:
    """A design spectrum from the command line's words: ``asce7:SDS=1.0,SD1=0.6,TL=8``,
    ``ec8:ag=3.0,ground=B,type=1[,damping=0.05,importance=1.0]``, or the name of a CSV
    table (`read_table`).

    Parameters
    ----------
    text : str
        The description.

    Returns
    -------
    DesignSpectrum
    """
    code, colon, rest = text.partition(":")
    if not colon or code not in ("asce7", "ec8"):
        return read_table(text)
    parameters: dict = {}
    for item in filter(None, (part.strip() for part in rest.split(","))):
        key, equals, value = item.partition("=")
        if not equals or not key.strip():
            raise ValueError(f"spectrum {text!r}: expected KEY=VALUE, got {item!r}")
        key, value = key.strip(), value.strip()
        if key == "ground":
            parameters[key] = value
        elif key == "type":
            if value not in ("1", "2"):
                raise ValueError(f"spectrum {text!r}: type must be 1 or 2; got {value!r}")
            parameters[key] = int(value)
        else:
            try:
                parameters[key] = float(value)
            except ValueError:
                raise ValueError(f"spectrum {text!r}: {key} = {value!r} is not a number") from None
    try:
        return design_spectrum(code, **parameters)
    except TypeError as exc:
        raise ValueError(f"spectrum {text!r}: {exc}") from None
    except ValueError as exc:
        raise ValueError(f"spectrum {text!r}: {exc}") from None


def read_table(path) -> DesignSpectrum:
    """A tabulated spectrum from a CSV file: a header ``period [s],sa [g]`` (the unit of Sa
    in brackets: g, or m/s^2 when it is m/s^2, m/s2 or absent), then rows of numbers;
    ``#`` lines and blank lines are passed over.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    DesignSpectrum
        A ``"table"`` spectrum (linear in T).
    """
    import re
    from pathlib import Path

    name = str(path)
    file = Path(path)
    if not file.is_file():
        raise ValueError(f"spectrum {name!r}: not asce7:..., ec8:... or an existing CSV file")
    lines = [
        (number, line)
        for number, line in enumerate(file.read_text(encoding="utf-8-sig").splitlines(), 1)
        if line.strip() and not line.lstrip().startswith("#")
    ]
    if len(lines) < 3:
        raise ValueError(f"{name}: needs a header (period,sa) and at least 2 rows")
    header = [cell.strip() for cell in lines[0][1].split(",")]
    if len(header) != 2:
        raise ValueError(f"{name}: the header must be two columns, period,sa; got {lines[0][1]!r}")
    unit = re.search(r"\[(.*?)\]", header[1])
    unit_text = unit.group(1).strip().replace("²", "^2") if unit else "m/s^2"
    units = {"g": "g", "m/s^2": "m/s2", "m/s2": "m/s2"}.get(unit_text)
    if units is None:
        raise ValueError(f"{name}: the unit of sa must be [g] or [m/s^2]; got [{unit_text}]")
    rows = []
    for number, line in lines[1:]:
        cells = line.split(",")
        try:
            values = [float(cell) for cell in cells]
        except ValueError:
            values = []
        if len(values) != 2 or not all(np.isfinite(values)):
            raise ValueError(f"{name}: line {number}: expected two numbers; got {line.strip()!r}")
        rows.append(values)
    data = np.array(rows)
    try:
        return design_spectrum("table", periods=data[:, 0], sa=data[:, 1], units=units)
    except ValueError as exc:
        raise ValueError(f"{name}: {exc}") from None
