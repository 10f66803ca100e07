"""Intensity measures of a ground-acceleration record, exact for the reading of its samples.

The record is read the way `solve` and `response_spectrum` read it: straight lines between
the samples (``interpolation="foh"``, default) or each sample held for one step (``"zoh"``),
from the first sample to the last (held, the last sample's own step lies past the record's
end and counts for nothing, PGA included). Every measure is an exact functional of that
reading:

- velocity and displacement start from rest at the first sample and are the exact
  integrals of the reading (for ``foh``: velocity piecewise quadratic, displacement
  piecewise cubic; for ``zoh``: linear and quadratic), and PGV and PGD are their largest
  magnitudes anywhere, between samples included (where the acceleration or the velocity
  changes sign inside a step);
- Arias intensity ``pi / (2 g) * integral a^2 dt``, CAV ``integral |a| dt`` and the
  Husid curve (the running integral of ``a^2``) follow `energy`:

  - ``energy="trapezoid"`` (default), the field's convention (PEER flatfiles, eqsig,
    SeismoSignal): ``a^2`` and ``|a|`` read as straight lines between the samples' values
    of ``a^2`` and ``|a|``, i.e. the trapezoid rule on the samples of ``a^2`` and ``|a|``
    (whatever `interpolation`; for a record that starts and ends at rest it is also the
    exact Arias integral of the band-limited reading of the samples, by Parseval). The
    Husid curve is then piecewise quadratic, and the times it reaches 5, 75 and 95 % of its
    end are the exact roots of that quadratic within the step (not rounded to samples).
    eqsig computes the same sums (``eqsig.im.calc_arias_intensity``: trapezoid of a^2
    times pi / (2 g)) but with g = 9.81 m/s^2 where specdyn uses 9.80665 (0.035 % apart).
  - ``energy="reading"``: exact integrals of ``a^2`` and ``|a|`` of the acceleration's own
    reading (``foh``: ``a`` a straight line, so ``a^2`` a parabola within the step and
    ``|a|`` kinked at a zero crossing inside a step; ``zoh``: held), the Husid curve cubic
    within a step (``foh``) or linear (``zoh``). On a typical record (El Centro 1940 NS at
    0.02 s) this Arias intensity is 4.3 % below the trapezoid rule's, CAV 2 % below: the
    straight line through the samples of ``a`` has less energy than the straight line
    through the samples of ``a^2``.
- the bracketed duration runs from the first to the last time ``|a|`` reaches the
  threshold (0.05 g by default), crossing times inside a step included.

The mean period ``Tm`` (Rathje, Abrahamson & Bray 1998) is
``sum(C_i^2 / f_i) / sum(C_i^2)`` over the Fourier amplitudes ``C_i`` of the samples at
the discrete frequencies ``0.25 <= f_i <= 20`` Hz, with the record padded with zeros to a
power of two long enough for ``df <= 0.05`` Hz (Rathje et al.'s condition). The amplitudes
are those of the samples (the discrete-time transform), as Rathje et al. computed them,
not the smoothed ones of a hold.

Units: accelerations in m/s^2 (converted from the record's unit with ``g = 9.80665``);
PGA m/s^2, PGV m/s, PGD m, Arias intensity m/s, CAV m/s, durations and Tm s.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np
import scipy.fft
import scipy.optimize
from numpy.typing import ArrayLike

from specdyn import _validation as check
from specdyn.units import STANDARD_GRAVITY, UnitError, acceleration_factor

#: The readings of a record that the measures are exact for.
READINGS = ("foh", "zoh")
#: How a^2 and |a| are integrated (Arias intensity, Husid curve, CAV).
ENERGY_RULES = ("trapezoid", "reading")
#: The unit of each measure.
UNITS = {
    "pga": "m/s^2",
    "pgv": "m/s",
    "pgd": "m",
    "arias": "m/s",
    "d5_75": "s",
    "d5_95": "s",
    "cav": "m/s",
    "bracketed_duration": "s",
    "tm": "s",
}
#: What each measure is, for tables.
DESCRIPTIONS = {
    "pga": "peak ground acceleration",
    "pgv": "peak ground velocity (exact between samples)",
    "pgd": "peak ground displacement (exact between samples)",
    "arias": "Arias intensity pi/(2g) int a^2 dt",
    "d5_75": "significant duration 5-75 % (Husid)",
    "d5_95": "significant duration 5-95 % (Husid)",
    "cav": "cumulative absolute velocity int |a| dt",
    "bracketed_duration": "bracketed duration |a| >= threshold",
    "tm": "mean period (Rathje et al. 1998, 0.25-20 Hz)",
}
#: Rathje et al.'s band (Hz) and largest frequency step (Hz) for the mean period.
TM_BAND = (0.25, 20.0)
TM_MAX_DF = 0.05


@dataclass(frozen=True)
class IntensityMeasures(Mapping):
    """The intensity measures of a record: a read-only mapping name -> value (a float).

    Keys ``pga``, ``pgv``, ``pgd``, ``arias``, ``d5_75``, ``d5_95``, ``cav``,
    ``bracketed_duration``, ``tm`` (`intensity_measures` makes it).

    Attributes
    ----------
    measures : mapping
        name -> value (float), in SI units; read-only (a view of the object's own copy).
    interpolation : str
        The reading of the samples the measures are exact for.
    threshold : float
        The bracketed duration's threshold (m/s^2).
    units : mapping
        name -> unit (``"m/s^2"``, ``"m/s"``, ``"m"``, ``"s"``); read-only.
    energy : str
        How ``a^2`` and ``|a|`` were integrated: ``"trapezoid"`` or ``"reading"``.

    Examples
    --------
    A constant 1 m/s^2 for 1 s: pgv 1 m/s, pgd 0.5 m, Arias intensity ``pi / (2 g)``.

    >>> import numpy as np, specdyn as sd
    >>> measures = sd.intensity_measures(np.linspace(0.0, 1.0, 101), np.ones(101))
    >>> round(measures["pgv"], 12), round(measures["pgd"], 12), round(measures["arias"], 9)
    (1.0, 0.5, 0.160176648)
    >>> measures.units["pgd"], measures.interpolation
    ('m', 'foh')
    """

    measures: Mapping[str, float]
    interpolation: str
    threshold: float
    units: Mapping[str, str] = field(default_factory=lambda: dict(UNITS))
    energy: str = "trapezoid"

    def __post_init__(self) -> None:
        values = {key: float(value) for key, value in dict(self.measures).items()}
        object.__setattr__(self, "measures", MappingProxyType(values))
        object.__setattr__(self, "units", MappingProxyType(dict(self.units)))
        object.__setattr__(self, "threshold", float(self.threshold))

    def __reduce__(self):  # a mapping proxy does not pickle: rebuild from plain copies
        fields = (dict(self.measures), self.interpolation, self.threshold, dict(self.units))
        return (type(self), (*fields, self.energy))

    def __getitem__(self, key: str) -> float:
        return self.measures[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self.measures)

    def __len__(self) -> int:
        return len(self.measures)

    def table(self) -> str:
        """The measures as an aligned text table.

        Returns
        -------
        str
            One line per measure: name, value, unit, what it is.

        Examples
        --------
        >>> import numpy as np, specdyn as sd
        >>> measures = sd.intensity_measures(np.linspace(0.0, 1.0, 101), np.ones(101))
        >>> print(measures.table().splitlines()[2])
        pgd                            0.5 m      peak ground displacement (exact between samples)
        """
        rows = [
            f"{name:<19} {value:>14.6g} {self.units[name]:<6} {DESCRIPTIONS[name]}"
            for name, value in self.measures.items()
        ]
        return "\n".join(rows)

    def __repr__(self) -> str:
        inner = ", ".join(f"{k}={v:.6g}" for k, v in self.measures.items())
        return f"IntensityMeasures({inner}; {self.interpolation}, {self.energy})"


def intensity_measures(
    t: ArrayLike,
    ag: ArrayLike,
    *,
    units: str = "m/s^2",
    interpolation: str = "foh",
    threshold: float = 0.05,
    energy: str = "trapezoid",
) -> IntensityMeasures:
    """PGA, PGV, PGD, Arias intensity, significant durations, CAV, bracketed duration and
    mean period of a ground-acceleration record, exact for the reading of its samples.

    Parameters
    ----------
    t : array_like (n,)
        Equally spaced times (s), at least 2.
    ag : array_like (n,)
        Ground acceleration at `t`, in `units`.
    units : str, optional
        The unit of `ag`: ``"m/s^2"`` (default), ``"g"``, ``"cm/s^2"``, ``"gal"``, ...
        (`specdyn.units.ACCELERATION_UNITS`). The measures are in SI whatever it is.
    interpolation : {"foh", "zoh"}, optional
        The reading of the samples: straight lines between them (default) or held.
    threshold : float, optional
        The bracketed duration's threshold, in g (default 0.05 g).
    energy : {"trapezoid", "reading"}, optional
        How Arias intensity, the Husid curve (D5-75, D5-95) and CAV integrate ``a^2`` and
        ``|a|``: the trapezoid rule on the samples of ``a^2`` and ``|a|`` (default, the
        convention of PEER flatfiles and eqsig; the Husid curve piecewise quadratic and
        its 5/75/95 % times exact for it), or exactly for the reading of `ag` itself
        (``"reading"``). PGA, PGV, PGD and the bracketed duration always follow the
        reading. See the module's notes.

    Returns
    -------
    IntensityMeasures
        A mapping with the keys ``pga`` (m/s^2), ``pgv`` (m/s), ``pgd`` (m), ``arias``
        (m/s, with g = 9.80665 m/s^2), ``d5_75``, ``d5_95`` (s), ``cav`` (m/s),
        ``bracketed_duration`` (s, 0 if `threshold` is never reached) and ``tm`` (s); its
        ``units`` attribute names each unit. See the module's notes for how each is
        computed.

    Raises
    ------
    ValueError
        If `t` is not equally spaced, `ag` does not match it or is not finite, `units` is
        not an acceleration unit, `interpolation` is not one of `READINGS`, `energy` not
        one of `ENERGY_RULES`, `threshold` is not positive, or `ag` is zero everywhere in
        the samples the reading uses (all of them for ``foh``, all but the last for
        ``zoh``): no durations exist then.

    References
    ----------
    Arias (1970); Husid (1969); Trifunac & Brady (1975); EPRI TR-100082 (1988, CAV);
    Rathje, Abrahamson & Bray, J. Geotech. Geoenviron. Eng. 124 (1998) 150-159 (Tm).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(1001) * 0.01
    >>> im = intensity_measures(t, np.full(t.size, 0.1), units="g")  # 10 s of 0.1 g
    >>> round(im["pgv"], 6), round(im["d5_95"], 9), im.units["arias"]
    (9.80665, 9.0, 'm/s')
    """
    times, dt = check.time_grid(t)
    a = check.as_finite_array(ag, "ag", copy=True)
    if a.shape != times.shape:
        raise ValueError(f"`ag` has shape {a.shape}; expected {times.shape} like `t`")
    try:
        a *= acceleration_factor(units)
    except UnitError as exc:
        raise ValueError(f"`units`: {exc}") from None
    check.check_choice(interpolation, "interpolation", READINGS)
    check.check_choice(energy, "energy", ENERGY_RULES)
    level = check.number(threshold, "threshold", low=0.0, low_open=True) * STANDARD_GRAVITY
    if not np.any(a if interpolation == "foh" else a[:-1]):
        raise ValueError("`ag` is zero everywhere: it has no durations (nor intensity)")
    left, right = a[:-1], a[1:]
    rule = "trapezoid" if energy == "trapezoid" else interpolation
    if rule == "trapezoid":
        steps = dt * (left * left + right * right) / 2
        absolute = dt * (np.abs(left) + np.abs(right)) / 2
    elif rule == "foh":
        steps = dt * (left * left + left * right + right * right) / 3
        absolute = _foh_abs_integrals(left, right, dt)
    else:
        steps = dt * left * left
        absolute = dt * np.abs(left)
    husid = np.concatenate([[0.0], np.cumsum(steps)])
    times_at = {p: _husid_time(husid, a, dt, p, rule) for p in (0.05, 0.75, 0.95)}
    pgv, pgd = _peak_velocity_and_displacement(a, dt, interpolation)
    values = {
        "pga": float(np.abs(a if interpolation == "foh" else a[:-1]).max()),
        "pgv": pgv,
        "pgd": pgd,
        "arias": float(np.pi / (2 * STANDARD_GRAVITY) * husid[-1]),
        "d5_75": times_at[0.75] - times_at[0.05],
        "d5_95": times_at[0.95] - times_at[0.05],
        "cav": float(absolute.sum()),
        "bracketed_duration": _bracketed(a, dt, level, interpolation),
        "tm": mean_period(a, dt),
    }
    return IntensityMeasures(values, interpolation, level, energy=energy)


def _foh_abs_integrals(left, right, dt):
    """Exact integral of |a| over each step of a straight line from `left` to `right`."""
    same = left * right >= 0
    total = np.abs(left) + np.abs(right)
    with np.errstate(invalid="ignore", divide="ignore"):
        crossing = dt * (left * left + right * right) / (2 * total)
    return np.where(same, dt * total / 2, crossing)


def _husid_time(husid, a, dt: float, fraction: float, rule: str) -> float:
    """The first time (from the first sample) at which the Husid curve reaches `fraction`
    of its end, from its exact form within the step (quadratic for the trapezoid rule,
    cubic for foh, linear for zoh)."""
    target = fraction * husid[-1]
    j = int(np.searchsorted(husid, target, side="left"))
    if j == 0:
        return 0.0
    k = j - 1  # husid[k] < target <= husid[k + 1]
    start, slope = a[k], a[k + 1] - a[k]
    if rule == "zoh":
        return float(k * dt + (target - husid[k]) / (start * start))
    if rule == "trapezoid":  # H = H_k + p s + q s^2 with p = a_k^2, q = (a_k+1^2 - p) / 2h
        p, q, c = start * start, (a[k + 1] ** 2 - start * start) / (2 * dt), target - husid[k]
        root = np.sqrt(max(p * p + 4 * q * c, 0.0))
        s = 2 * c / (p + root) if p + root > 0 else 0.0  # the stable root of q s^2 + p s = c
        return float(k * dt + min(max(s, 0.0), dt))

    def gap(s: float) -> float:
        x = s / dt
        return (
            husid[k]
            + dt * (start * start * x + start * slope * x * x + slope * slope * x**3 / 3)
            - target
        )

    if gap(dt) <= 0:  # round-off between the running sum and the step's cubic
        return (k + 1) * dt
    s = scipy.optimize.brentq(gap, 0.0, dt, xtol=1e-15 * dt, rtol=4 * np.finfo(float).eps)
    return k * dt + float(s)


def _peak_velocity_and_displacement(a, dt: float, interpolation: str) -> tuple[float, float]:
    """The largest |v| and |d| of the exact integrals of the reading (from rest), with
    their turning points inside the steps."""
    left, right = a[:-1], a[1:]
    slope = (right - left) if interpolation == "foh" else np.zeros_like(left)
    # per step: v(s) = v_k + a_k s + b s^2 / (2h); d(s) = d_k + v_k s + a_k s^2/2 + b s^3/(6h)
    dv = dt * left + slope * dt / 2
    v = np.concatenate([[0.0], np.cumsum(dv)])
    dd = dt * v[:-1] + dt * dt * left / 2 + slope * dt * dt / 6
    d = np.concatenate([[0.0], np.cumsum(dd)])
    vk, dk = v[:-1], d[:-1]
    pgv = float(np.abs(v).max())
    if interpolation == "foh":
        turns = left * right < 0  # a changes sign inside the step: v turns there
        if turns.any():
            b = slope[turns]
            pgv = max(pgv, float(np.abs(vk[turns] - left[turns] ** 2 * dt / (2 * b)).max()))
    # d turns where v(s) = 0 inside the step: A s^2 + B s + C = 0
    A, B, C = slope / (2 * dt), left, vk
    candidates = []
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        disc = B * B - 4 * A * C
        root = np.sqrt(np.where(disc >= 0, disc, np.nan))
        q = -(B + np.copysign(root, B)) / 2
        linear = -C / B
        for s in (np.where(A == 0, linear, q / A), np.where(A == 0, np.nan, C / q)):
            inside = (s > 0) & (s < dt)
            if inside.any():
                si = s[inside]
                value = dk[inside] + vk[inside] * si + left[inside] * si**2 / 2
                value = value + slope[inside] * si**3 / (6 * dt)
                candidates.append(np.abs(value).max())
    pgd = max([float(np.abs(d).max())] + [float(c) for c in candidates])
    return pgv, pgd


def _bracketed(a, dt: float, level: float, interpolation: str) -> float:
    """From the first to the last time |a| reaches `level` (0 if it never does)."""
    if interpolation == "zoh":
        above = np.flatnonzero(np.abs(a[:-1]) >= level)
        return 0.0 if above.size == 0 else float((above[-1] + 1 - above[0]) * dt)
    above = np.flatnonzero(np.abs(a) >= level)
    if above.size == 0:
        return 0.0
    first, last = int(above[0]), int(above[-1])
    start = 0.0
    if first > 0:  # |a| rises through the level inside the step before `first`
        before, after = a[first - 1], a[first]
        start = (first - 1 + (np.copysign(level, after) - before) / (after - before)) * dt
    end = (a.size - 1) * dt
    if last < a.size - 1:  # and falls through it inside the step after `last`
        here, after = a[last], a[last + 1]
        end = (last + (np.copysign(level, here) - here) / (after - here)) * dt
    return float(end - start)


def mean_period(a: ArrayLike, dt: float) -> float:
    """Rathje et al.'s (1998) mean period of the samples `a` at step `dt` (s).

    Parameters
    ----------
    a : array_like (n,)
        The acceleration samples (any unit: it cancels).
    dt : float
        The step (s).

    Returns
    -------
    float
        ``sum(C_i^2 / f_i) / sum(C_i^2)`` over the discrete frequencies
        ``0.25 <= f_i <= 20`` Hz (up to the Nyquist frequency) of the samples padded with
        zeros to the smallest power of two with ``1 / (N dt) <= 0.05`` Hz; NaN if no
        amplitude there is non-zero.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(4096) * 0.01
    >>> round(mean_period(np.sin(2 * np.pi * 100 / 40.96 * t), 0.01), 12)  # 100 bins: 0.4096 s
    0.4096
    """
    samples = check.as_finite_array(a, "a")
    dt = check.number(dt, "dt", low=0.0, low_open=True)
    size = max(samples.size, int(np.ceil(1 / (TM_MAX_DF * dt) - 1e-9)))
    size = 1 << (size - 1).bit_length()
    amplitude = np.abs(scipy.fft.rfft(samples, size))
    f = np.arange(amplitude.size) / (size * dt)
    low, high = TM_BAND
    band = (f >= low * (1 - 1e-12)) & (f <= high * (1 + 1e-12))
    power = amplitude[band] ** 2
    if not power.sum() > 0:
        return float("nan")
    return float(np.sum(power / f[band]) / power.sum())
