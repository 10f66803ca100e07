"""The alternate constructors of a model: Rayleigh damping (from coefficients, from two
(omega, ratio) pairs, from two modes' ratios), a shear building, modal damping.

Functions of the class they build (`cls`), bound as `System`'s classmethods
(``System.rayleigh = classmethod(rayleigh)``), so that this module never imports the
model; `specdyn.build` offers them as plain functions (``sd.rayleigh``, ...). The numerics
are `specdyn.damping`'s and `specdyn.buildings`'.
"""

from __future__ import annotations

from typing import Any, TypeVar

import numpy as np
from numpy.typing import ArrayLike

from specdyn import _validation as check
from specdyn import damping as _damping
from specdyn._renamed import former_name
from specdyn.buildings import shear_building_matrices
from specdyn.matrices import lumped

Model = TypeVar("Model")


def _make(cls: type[Model]) -> Any:
    """The class as a constructor of M, C, K (typed as any: this module does not import it)."""
    return cls


def rayleigh(
    cls: type[Model], M: ArrayLike, K: ArrayLike, alpha: float, beta: float, **truncation: Any
) -> Model:
    """A system with Rayleigh damping ``C = alpha M + beta K``.

    Parameters
    ----------
    M, K : array_like or sparse matrix (n, n)
        Mass (or lumped masses) and stiffness.
    alpha, beta : float
        The Rayleigh coefficients.
    **truncation
        ``n_modes=`` or ``cutoff=`` as for `System`.

    Returns
    -------
    System
        The model, with ``rayleigh_coefficients`` ``(alpha, beta)``.

    Raises
    ------
    ValueError
        As for `System` (shapes, symmetry, definiteness, finite values).

    Examples
    --------
    Each mode gets ``zeta = alpha / (2 omega) + beta omega / 2``:

    >>> import numpy as np, specdyn as sd
    >>> M, K = np.eye(2), np.array([[200.0, -100.0], [-100.0, 100.0]])
    >>> system = sd.System.rayleigh(M, K, 0.1, 0.002)
    >>> w = system.natural_frequencies
    >>> system.damping_ratios.round(8), (0.1 / (2 * w) + 0.002 * w / 2).round(8)
    (array([0.01427051, 0.01927051]), array([0.01427051, 0.01927051]))
    """
    system = _make(cls)(*_damping.rayleigh_matrices(M, K, alpha, beta), **truncation)
    system.__dict__["rayleigh_coefficients"] = (float(alpha), float(beta))  # construction
    return system


def rayleigh_from_ratios(
    cls: type[Model],
    M: ArrayLike,
    K: ArrayLike,
    first: tuple[float, float],
    second: tuple[float, float],
    *,
    overdamped: bool = False,
    **truncation: Any,
) -> Model:
    """Rayleigh damping that gives ratio zeta_i at frequency omega_i (rad/s), i = 1, 2.

    ``zeta(omega) = alpha / (2 omega) + beta omega / 2`` through the two (omega, zeta)
    pairs. The coefficients are kept as ``system.rayleigh_coefficients``.

    Parameters
    ----------
    M, K : array_like or sparse matrix (n, n)
        Mass (or lumped masses) and stiffness.
    first, second : tuple of float
        ``(omega_i, zeta_i)``, each ratio a fraction of critical (0.05 for 5 %).
    overdamped : bool
        Allow target ratios above 1 (over-critical); refused by default.
    **truncation
        ``n_modes=`` or ``cutoff=`` as for `System`.

    Returns
    -------
    System
        The model.

    Raises
    ------
    ValueError
        For a ratio above 1 (a percentage?) without `overdamped`, a negative one, or
        frequencies that are not positive and different.

    Examples
    --------
    5 % at 5 and at 20 rad/s: ``alpha = 2 zeta w1 w2 / (w1 + w2) = 0.4``, ``beta = 2 zeta
    / (w1 + w2) = 0.004``.

    >>> import numpy as np, specdyn as sd
    >>> M, K = np.eye(2), np.array([[200.0, -100.0], [-100.0, 100.0]])
    >>> system = sd.System.rayleigh_from_ratios(M, K, (5.0, 0.05), (20.0, 0.05))
    >>> [round(c, 12) for c in system.rayleigh_coefficients]
    [0.4, 0.004]
    """
    alpha, beta = _damping.coefficients_from_ratios(first, second, overdamped=overdamped)
    return _make(cls).rayleigh(M, K, alpha, beta, **truncation)


def rayleigh_from_mode_ratios(
    cls: type[Model],
    M: ArrayLike,
    K: ArrayLike,
    mode_numbers: tuple[int, int] | None = None,
    ratios: tuple[float, float] | None = None,
    *,
    overdamped: bool = False,
    **truncation: Any,
) -> Model:
    """Rayleigh damping with ratio ``ratios[i]`` in mode ``mode_numbers[i]`` of the
    undamped system, i = 1, 2 (the engineer's usual choice: modes 1 and 3, 5 %).

    Parameters
    ----------
    M, K : array_like or sparse matrix (n, n)
        Mass (or lumped masses) and stiffness.
    mode_numbers : tuple of int
        Two mode numbers, 1-based (formerly `modes`, still taken as a keyword with a
        FutureWarning when it is a pair).
    ratios : tuple of float
        Their damping ratios, fractions of critical (0.05 for 5 %).
    overdamped : bool
        Allow ratios above 1 (over-critical); refused by default.
    **truncation
        ``n_modes=`` or ``cutoff=`` as for `System`.

    Returns
    -------
    System
        The model.

    Raises
    ------
    ValueError
        For a ratio above 1 (a percentage?) without `overdamped`, or mode numbers
        out of range.

    Examples
    --------
    >>> import numpy as np, specdyn as sd
    >>> K = 1e4 * np.array([[2.0, -1.0], [-1.0, 1.0]])
    >>> system = sd.System.rayleigh_from_mode_ratios(np.eye(2), K, (1, 2), (0.05, 0.05))
    >>> [round(float(z), 6) for z in system.damping_ratios]
    [0.05, 0.05]
    """
    former = truncation.get("modes")
    if mode_numbers is None and former is not None and np.shape(former) == (2,):
        mode_numbers = former_name(truncation.pop("modes"), "modes", None, "mode_numbers")
    _damping.check_mode_ratios(mode_numbers, ratios, overdamped=overdamped)
    mass = lumped(M)
    undamped = _make(cls)(mass, _damping.no_damping(mass), K, **truncation)
    first, second = _damping.mode_ratio_pairs(undamped.modes.omega, mode_numbers, ratios)
    return _make(cls).rayleigh_from_ratios(
        mass, K, first, second, overdamped=overdamped, **truncation
    )


def shear_building(
    cls: type[Model],
    masses: ArrayLike,
    stiffnesses: ArrayLike,
    damping: ArrayLike | None = None,
    *,
    overdamped: bool = False,
) -> Model:
    """A shear building.

    Parameters
    ----------
    masses : array_like (n,)
        Floor masses m_1..m_n, bottom up.
    stiffnesses : array_like (n,)
        Storey stiffnesses k_1..k_n (k_1 between the ground and floor 1).
    damping : float or array_like (n,), optional
        A modal damping ratio for all modes, or one per mode (fractions of critical:
        0.05 for 5 %); None: undamped.
    overdamped : bool
        Allow ratios above 1 (over-critical); refused by default.

    Returns
    -------
    System
        The model.

    Raises
    ------
    ValueError
        For masses or stiffnesses that are not positive, or a damping ratio above 1
        (a percentage?) without `overdamped`.

    Examples
    --------
    >>> import specdyn as sd
    >>> building = sd.System.shear_building([1e5, 1e5], [2e8, 1e8], damping=0.05)
    >>> building.K.tolist()
    [[300000000.0, -100000000.0], [-100000000.0, 100000000.0]]
    """
    M, K = shear_building_matrices(masses, stiffnesses)
    if damping is None:
        return _make(cls)(M, np.zeros_like(K), K)
    check.damping_ratios(damping, "damping", overdamped=overdamped)
    return _make(cls).modal_damping(M, K, damping, overdamped=overdamped)


def modal_damping(
    cls: type[Model], M: ArrayLike, K: ArrayLike, zetas: ArrayLike, *, overdamped: bool = False
) -> Model:
    """A system whose mode k has damping ratio ``zetas[k]``.

    ``C = M Phi diag(2 zeta_k omega_k) Phi.T M`` with the mass-normalised modes Phi
    of (K, M); rigid-body modes get no damping.

    Parameters
    ----------
    M, K : array_like (n, n)
        Mass (or lumped masses) and stiffness.
    zetas : float or array_like (n,)
        One ratio for all modes, or one per mode (fractions of critical: 0.05 for 5 %).
    overdamped : bool
        Allow ratios above 1 (over-critical modes); refused by default.

    Returns
    -------
    System
        The model.

    Raises
    ------
    ValueError
        For a negative ratio, or one above 1 (a percentage?) without `overdamped`.

    Examples
    --------
    >>> import numpy as np, specdyn as sd
    >>> M, K = np.eye(2), np.array([[200.0, -100.0], [-100.0, 100.0]])
    >>> system = sd.System.modal_damping(M, K, [0.02, 0.05])
    >>> system.damping_ratios.round(12), system.is_classically_damped
    (array([0.02, 0.05]), True)
    """
    ratios = check.damping_ratios(zetas, "zetas", overdamped=overdamped)
    M = lumped(M)
    undamped = _make(cls)(M, np.zeros_like(check.square_matrix(M, "M")), K)
    damping = _damping.modal_damping_matrix(undamped.M, undamped.modes, ratios)
    return _make(cls)(undamped.M, damping, undamped.K)
