"""The result of a response-spectrum analysis (`specdyn.rsa`)."""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True, repr=False)
class ResponseSpectrumAnalysis:
    """The result of `response_spectrum_analysis`.

    Attributes
    ----------
    periods : ndarray (n_modes,)
        The modes' periods (s), ascending frequency.
    damping : ndarray (n_modes,)
        Their damping ratios.
    participation : ndarray (n_modes,) or (n_directions, n_modes)
        Effective modal mass ratios ``Gamma_k^2 / (r^T M r)``; for complex modes, each
        mode's share of the static base shear (real, summing to 1 over all modes).
    sa : ndarray like `participation`
        The spectral accelerations used, in the model's `length`/s^2 (m/s^2 by default).
    modal : dict of str to ndarray
        Per-mode peaks of each quantity, the modes on the first axis (after the directions
        for several): ``"u"`` (n_modes, n_dof), ``"a_abs"`` (n_modes, n_dof),
        ``"base_shear"`` (n_modes,) and with storey heights ``"drift"``,
        ``"drift_ratio"``, ``"storey_shear"`` (n_modes, n_dof) and
        ``"overturning_moment"`` (n_modes,). Real modes: signed; complex modes: the
        modes' peaks ``sqrt(displacement part^2 + velocity part^2)``.
    combined : dict of str to ndarray
        Each quantity combined over the modes (and the residual, and the directions):
        ``combined["u"]`` (n_dof,), ``combined["base_shear"]`` a scalar.
    residual : dict of str to ndarray, or None
        The missing-mass (residual rigid) response, None without the correction.
    combination : str
        The modal combination rule.
    classical : bool
        Whether the real modes were used (classical damping) or the complex modes.
    info : dict
        What was done: spectrum, rigid acceleration (in `length`/s^2), modes, directions,
        ``length``, ``spectrum_damping`` (the ratios the spectrum holds; None for a
        callable Sa(T, zeta)) and ``path`` (real or complex modes).
    by_direction : tuple of ResponseSpectrumAnalysis
        For several directions, each one's analysis (empty for one direction).

    Examples
    --------
    One dof (m = 1, k = 100, 5 % damping): its peak is ``Sa(T) / omega^2`` and its base
    shear ``m Sa(T)``, with ASCE 7's ``Sa = SD1 / T`` at T = 0.628 s.

    >>> import numpy as np, specdyn as sd
    >>> spectrum = sd.design_spectrum("asce7", SDS=1.0, SD1=0.6, TL=8.0)
    >>> rsa = sd.response_spectrum_analysis(sd.System(1.0, 1.0, 100.0), spectrum)
    >>> sa = 0.6 * 9.80665 / (2 * np.pi / 10.0)
    >>> round(float(rsa.combined["u"][0]), 9), round(sa / 100.0, 9)
    (0.093646609, 0.093646609)
    >>> round(float(rsa.combined["base_shear"]), 9), round(sa, 9)
    (9.364660936, 9.364660936)
    """

    periods: NDArray[np.float64]
    damping: NDArray[np.float64]
    participation: NDArray[np.float64]
    sa: NDArray[np.float64]
    modal: dict
    combined: dict
    residual: dict | None
    combination: str
    classical: bool
    info: dict = field(default_factory=dict)
    by_direction: tuple = ()

    def to_csv(self, path: str | Path) -> None:
        """Write the combined values (and the modal ones for one direction) as CSV.

        Columns: quantity, index (1-based dof, 0 for a scalar), combined, then for one
        direction the residual and the mode-by-mode peaks; the first rows give each mode's
        period [s], damping, participation and Sa (in ``info["sa_units"]``, m/s^2 by default).

        Parameters
        ----------
        path : str or Path
            The file to write.

        Examples
        --------
        >>> import pathlib, tempfile, specdyn as sd
        >>> spectrum = sd.design_spectrum("asce7", SDS=1.0, SD1=0.6, TL=8.0)
        >>> rsa = sd.response_spectrum_analysis(sd.System(1.0, 1.0, 100.0), spectrum)
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "rsa.csv"
        >>> rsa.to_csv(path)
        >>> print(path.read_text().splitlines()[0])
        quantity,index,combined,residual,mode 1
        """
        rows: list[list[Any]] = []
        m = self.periods.size
        if self.by_direction:
            header = ["quantity", "index", "combined"] + [
                f"direction {d + 1}" for d in range(len(self.by_direction))
            ]
            for name, value in self.combined.items():
                parts = [np.atleast_1d(r.combined[name]) for r in self.by_direction]
                for i, total in enumerate(np.atleast_1d(value)):
                    index = 0 if np.ndim(value) == 0 else i + 1
                    rows.append([name, index, total] + [p[i] for p in parts])
        else:
            header = ["quantity", "index", "combined", "residual"] + [
                f"mode {k + 1}" for k in range(m)
            ]
            for name, values in (
                ("period [s]", self.periods),
                ("damping", self.damping),
                ("participation", self.participation),
                (f"sa [{self.info.get('sa_units', 'm/s^2')}]", self.sa),
            ):
                rows.append([name, "", "", ""] + list(values))
            for name, value in self.combined.items():
                modal = (
                    self.modal[name].reshape(m, -1)
                    if name in self.modal
                    else np.full((m, np.size(value)), "", dtype=object)
                )
                residual = np.atleast_1d(self.residual[name]) if self.residual is not None else None
                for i, total in enumerate(np.atleast_1d(value)):
                    index = 0 if np.ndim(value) == 0 else i + 1
                    rest = "" if residual is None else residual[i]
                    rows.append([name, index, total, rest] + list(modal[:, i]))
        with open(path, "w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(header)
            for row in rows:
                writer.writerow([f"{x:.17g}" if isinstance(x, float) else x for x in row])

    def __repr__(self) -> str:
        share = np.atleast_2d(self.participation).sum(axis=1)
        return (
            f"ResponseSpectrumAnalysis({self.periods.size} modes, {self.combination}, "
            f"{'real' if self.classical else 'complex'} modes, participation "
            f"{', '.join(f'{100 * s:.1f} %' for s in share)}, base shear "
            f"{float(self.combined['base_shear']):.6g})"
        )
