"""Response-spectrum analysis: modal peaks of every quantity, combined per quantity.

The ground acceleration ``a_g`` acts in `direction` r: ``M u'' + C u' + K u = -M r a_g``.
Mode k (classical damping) answers with ``u_k = phi_k Gamma_k Sd_k``, ``Gamma_k =
phi_k^T M r`` and ``Sd_k = Sa(T_k) / w_k^2``; every other quantity is a linear map of u
(forces are the elastic forces ``K u``, the absolute accelerations the pseudo-accelerations
``M^-1 K u``), applied mode by mode before the modes are combined. Non-classically damped
systems go through their complex modes: each is an oscillator (w_k = |lambda_k|,
zeta_k = -Re lambda_k / w_k) whose displacement and velocity both drive the response, and
CQC is the random-vibration combination of all those parts (`specdyn.combination`).
"""

from __future__ import annotations

import functools
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg
import scipy.sparse
import scipy.sparse.linalg
from numpy.typing import ArrayLike, NDArray

from specdyn import _rsa_equivalence as equivalence
from specdyn import _validation as check
from specdyn import units as _units
from specdyn._rsa_result import ResponseSpectrumAnalysis
from specdyn._spectrum_input import spectrum_reader, spectrum_values
from specdyn.combination import (
    COMBINATIONS,
    combine,
    cqc_correlation,
    oscillator_correlations,
)
from specdyn.system import System

__all__ = ["ResponseSpectrumAnalysis", "response_spectrum_analysis"]

#: Directional combination rules for two or three directions.
DIRECTIONAL_RULES = ("srss", "100-30")
#: How the peaks are found: "auto" (the modes, or the random-vibration equivalence for
#: memory terms), "modes", "random-vibration" (through the exact FRF).
METHODS = ("auto", "modes", "random-vibration")
#: A warning is given when the modes used hold less than this fraction of r^T M r.
PARTICIPATION_TARGET = 0.90


@dataclass(frozen=True)
class _ModalBasis:
    """Per mode (unit Sd): the displacement parts `a` (and velocity parts `b`) of u."""

    omega: NDArray[np.float64]
    zeta: NDArray[np.float64]
    a: NDArray[np.float64]  # (n_modes, n_dof)
    b: NDArray[np.float64] | None  # (n_modes, n_dof), complex modes only
    participation: NDArray[np.float64]
    static: NDArray[np.float64] | None  # K^-1 M r, the static response to a unit a_g
    n_available: int


def response_spectrum_analysis(
    system: System,
    spectrum: Any,
    direction: ArrayLike | None = None,
    *,
    combination: str = "cqc",
    n_modes: int | None = None,
    missing_mass: bool = True,
    storey_heights: ArrayLike | None = None,
    rigid_sa: float | None = None,
    directional_combination: str = "srss",
    spectrum_units: str | None = None,
    length: str = "m",
    method: str = "auto",
) -> ResponseSpectrumAnalysis:
    """Response-spectrum analysis of a linear system under a ground acceleration.

    Parameters
    ----------
    system : System
        Viscous damping, classical or not, or memory terms (by the random-vibration
        equivalence, see `method`). A system of its lowest modes
        (``modes=``/``cutoff=``, sparse) needs classical damping in them; the modes it keeps
        are the modes available, the missing mass (``K^-1`` by a sparse factorisation)
        stands for the rest.
    spectrum : DesignSpectrum, ResponseSpectrum, callable, or sequence of pairs
        The pseudo-acceleration spectrum in m/s^2 (converted to the model's `length`): a
        `design_spectrum`; a record's `response_spectrum` (its ``psa``, linear in T between
        its periods; with several damping ratios, linear between them at each mode's
        ratio); a callable ``Sa(T)`` of the periods in s (a 1-D array, or one period at a
        time), or ``Sa(T, zeta)`` when it takes two arguments. For two or three directions,
        a sequence of ``(direction, spectrum)`` pairs (and `direction` None).
    direction : array_like (n_dof,), optional
        The influence vector r (ones by default): entries 0 or 1, or direction cosines (a
        dof at an angle to the ground motion), all within [-1, 1]. The ground
        acceleration's size is the spectrum's, and every response scales with r (the base
        shear and the masses' participation with r^2): a vector with an entry outside
        [-1, 1] is refused (scale the spectrum instead).
    combination : {"cqc", "srss", "abs", "nrc-10%", "grp"}
        The modal combination rule: CQC (Der Kiureghian; complex modes: from the
        oscillators' displacement and velocity correlations), SRSS, absolute sum, US NRC
        RG 1.92's ten-percent method or grouping method (modes within 10 % in frequency).
    n_modes : int, optional
        Use the lowest `n_modes` modes (all by default).
    missing_mass : bool
        Add the residual rigid response of the modes left out: the static response
        ``(K^-1 M r - sum_k phi_k Gamma_k / w_k^2) Sa_rigid`` (complex modes: each mode's
        static part), combined with the modes by SRSS (added for "abs").
    storey_heights : float or array_like (n_dof,), optional
        The dofs are floors in one direction, bottom to top, with these storey heights (m):
        adds drift ``u_i - u_(i-1)``, drift ratio ``drift_i / h_i``, storey shear
        ``sum_(j>=i) (K u)_j`` and the overturning moment at the base ``sum_j z_j (K u)_j``.
    rigid_sa : float, optional
        The rigid (zero-period) acceleration for the missing mass, m/s^2 (converted to
        `length`/s^2 like the spectrum); by default the
        spectrum's: ``zpa`` of a design spectrum, the psa at the shortest period of a
        record's spectrum, ``Sa(0)`` of a callable.
    directional_combination : {"srss", "100-30"}
        Several directions: the square root of the sum of squares of each quantity's
        combined values, or the largest of ``|R_1| + 0.3 |R_2| + 0.3 |R_3|`` over the
        choices of the full direction.
    spectrum_units : {"m/s^2", "g"}, optional
        The unit of a record's `response_spectrum` (which is in the unit of its record and
        carries none) or of a callable's values; m/s^2 by default. Not for a design
        spectrum, which gives m/s^2 itself.
    length : {"m", "cm", "mm", "ft", "in"}
        The model's length unit: Sa (m/s^2) is converted to `length`/s^2, so that u comes
        out in `length` (forces then in the model's force unit). Metres by default.
    method : {"auto", "modes", "random-vibration"}
        ``"modes"``: the modal peaks, combined (real modes for classical damping, complex
        modes otherwise). ``"random-vibration"``: each quantity's peak is its stationary
        RMS under the spectrum-compatible ground-acceleration PSD
        ``S0(w) = 2 zeta_s Sa(2 pi / w, zeta_s)^2 / (pi w)`` (two-sided, rad/s; zeta_s the
        spectrum's damping ratio: a design spectrum's `damping`, a record's spectrum's one
        ratio or 0.05 among several, 0.05 for a callable), integrated over the exact FRF
        of the system, memory terms included (`random_response`); no modal table
        (`modal` is empty), no missing mass (the FRF holds every mode), CQC only, all
        modes. ``"auto"`` (default): the random-vibration path for a system with memory
        terms, the modes otherwise. ``info["path"]`` says which was used.

    Returns
    -------
    ResponseSpectrumAnalysis
        The modes' periods, ratios, participation and Sa, each quantity per mode and
        combined.

    Raises
    ------
    ValueError
        For memory terms with ``method="modes"`` (or `n_modes` or a rule other than CQC
        on the random-vibration path), non-classical damping in a truncated system,
        over-damped or
        rigid complex modes, a
        rigid-body mode moved by the ground, a bad rule, spectrum, direction, heights or
        `n_modes`, or a spectrum value that is negative, not finite or out of its range.
    TypeError
        If `system` is not a System.

    Warns
    -----
    UserWarning
        When the modes used hold less than 90 % of the mass ``r^T M r`` (the message says
        whether the missing-mass correction accounts for the rest); once when the spectrum
        is for one damping ratio (a design spectrum's `damping`, a record's spectrum at one
        ratio, a one-argument callable taken as 5 %) and a mode has another (ratios within
        1e-9 are the same): Sa is then used as it is, with no correction for damping. A
        callable ``Sa(T, zeta)`` or a record's spectrum at several ratios that covers the
        modes' ratios gives no warning.

    Notes
    -----
    The random-vibration equivalence, exactly: for a stationary white-noise ground
    acceleration, with the spectrum taken as the modes' stationary RMS pseudo-accelerations
    ``w_k^2 sigma_k`` (``sigma_k^2 = pi S0 / (2 zeta_k w_k^3)``, S0 the two-sided PSD,
    i.e. equal peak factors), CQC gives the stationary RMS of every displacement quantity
    (u, drift, the elastic forces) exactly, for classical damping (the real modes,
    Der Kiureghian's rho) and for non-classical viscous damping (the complex modes). The
    pseudo-acceleration a_abs leaves out the damping forces.

    Examples
    --------
    >>> import specdyn as sd
    >>> building = sd.System.shear_building([2e5, 2e5, 1.5e5], [4e8, 3e8, 2e8], damping=0.05)
    >>> spectrum = sd.design_spectrum("asce7", SDS=1.0, SD1=0.6, TL=8.0)
    >>> ra = sd.response_spectrum_analysis(building, spectrum, storey_heights=3.5)
    >>> ra.modal["u"].shape, ra.combined["u"].shape
    ((3, 3), (3,))
    >>> round(float(ra.participation.sum()), 6)
    1.0
    """
    if isinstance(spectrum, (list, tuple)):
        return _several_directions(
            system,
            spectrum,
            direction,
            dict(
                combination=combination,
                n_modes=n_modes,
                missing_mass=missing_mass,
                storey_heights=storey_heights,
                rigid_sa=rigid_sa,
                spectrum_units=spectrum_units,
                length=length,
                method=method,
            ),
            directional_combination,
        )
    check.check_choice(combination, "combination", COMBINATIONS)
    check.flag(missing_mass, "missing_mass")
    if method in COMBINATIONS:
        raise ValueError(
            f"unknown `method` {method!r}; valid values are {', '.join(map(repr, METHODS))} "
            f"(the modal rule: give combination={method!r})"
        )
    check.check_choice(method, "method", METHODS)
    _check_system(system, method)
    r = check.influence_vector(direction, system.n_dof)
    if np.any(np.abs(r) > 1 + 1e-12):
        raise ValueError(
            "`direction` must hold 0/1 entries or direction cosines, within [-1, 1]; got an "
            f"entry {float(r[np.argmax(np.abs(r))]):g}: the responses scale with it (the base "
            "shear with its square), so scale the spectrum instead"
        )
    reader = spectrum_reader(spectrum, spectrum_units)
    if not isinstance(length, str) or length not in _units.LENGTH_UNITS:
        raise ValueError(
            f"`length` must be one of {', '.join(map(repr, _units.LENGTH_UNITS))}; got {length!r}"
        )
    to_model = 1.0 / _units.LENGTH_UNITS[length]  # m/s^2 -> length/s^2
    if method == "random-vibration" or (method == "auto" and system.memory):
        return _by_equivalence(system, reader, r, length, combination, n_modes, storey_heights)
    basis = _modal_basis(system, r)
    m = (
        basis.n_available
        if n_modes is None
        else check.whole_number(n_modes, "n_modes", low=1, high=basis.n_available)
    )
    omega, zeta = basis.omega[:m], basis.zeta[:m]
    periods = 2 * np.pi / omega
    sa = spectrum_values(reader, periods, zeta) * to_model
    mismatch = reader.mismatch(zeta)
    if mismatch is not None:
        warnings.warn(mismatch, UserWarning, stacklevel=2)
    sd = sa / omega**2
    maps = _quantity_maps(system, r, storey_heights)
    modal_a = {name: f(basis.a[:m] * sd[:, None]) for name, f in maps.items()}
    modal_b = (
        None
        if basis.b is None
        else {name: f(basis.b[:m] * sd[:, None]) for name, f in maps.items()}
    )
    correlation = None  # made once for all the quantities
    if combination == "cqc":
        correlation = (
            cqc_correlation(omega, zeta)
            if modal_b is None
            else oscillator_correlations(omega, zeta)
        )
    combined = {}
    for name in maps:
        velocity = None if modal_b is None else modal_b[name]
        combined[name] = combine(
            modal_a[name], combination, omega, zeta, velocity, correlation=correlation
        )
    share = float(basis.participation[:m].sum())
    residual = None
    rigid = None
    if missing_mass:
        rigid = (
            (None if reader.zpa is None else reader.zpa * to_model)
            if rigid_sa is None
            else check.number(rigid_sa, "rigid_sa", low=0.0) * to_model
        )
        if rigid is None and (m < basis.n_available or system.truncated):
            raise ValueError(
                "`spectrum` has no rigid (zero-period) acceleration for the missing mass: "
                "give `rigid_sa` (m/s^2) or missing_mass=False"
            )
        if rigid is not None:
            if basis.static is None:
                raise ValueError(
                    "`system` has a singular stiffness: the missing-mass correction needs "
                    "K^-1; give missing_mass=False"
                )
            static = basis.static - (basis.a[:m] / omega[:, None] ** 2).sum(axis=0)
            residual = {name: f(static * rigid) for name, f in maps.items()}
            for name in maps:
                if combination == "abs":
                    combined[name] = combined[name] + np.abs(residual[name])
                else:
                    combined[name] = np.hypot(combined[name], residual[name])
    if share < PARTICIPATION_TARGET:
        rest = (
            "the missing-mass correction accounts for the rest"
            if residual is not None
            else "the rest is left out (missing_mass=False)"
        )
        warnings.warn(
            f"the {m} mode(s) used hold {100 * share:.1f} % of the mass r^T M r "
            f"(less than {100 * PARTICIPATION_TARGET:.0f} %); {rest}",
            UserWarning,
            stacklevel=2,
        )
    modal = (
        modal_a
        if modal_b is None
        else {name: np.hypot(modal_a[name], modal_b[name]) for name in maps}
    )
    tables: tuple[dict[str, Any], ...] = (modal, combined, residual or {})
    for table in tables:
        for name, value in table.items():
            if np.ndim(value) == 0:
                table[name] = np.float64(value)  # a scalar quantity is a scalar
            else:
                value.setflags(write=False)
    info = {
        "spectrum": reader.name,
        "rigid_sa": rigid,
        "modes_used": m,
        "modes_available": basis.n_available,
        "participation_used": share,
        "direction": _frozen(r),
        "length": length,
        "sa_units": f"{length}/s^2",
        "spectrum_damping": reader.ratios,
        "path": "real modes (CQC of the modal peaks)"
        if basis.b is None
        else "complex modes (random-vibration combination of the oscillators)",
    }
    return ResponseSpectrumAnalysis(
        _frozen(periods),
        _frozen(zeta),
        _frozen(basis.participation[:m]),
        _frozen(sa),
        modal,
        combined,
        residual,
        combination,
        basis.b is None,
        info,
    )


def _frozen(array: NDArray[np.float64]) -> NDArray[np.float64]:
    out = np.array(array, dtype=float)
    out.setflags(write=False)
    return out


def _check_system(system: Any, method: str) -> None:
    if not isinstance(system, System):
        raise TypeError(f"`system` must be a specdyn System; got {type(system).__name__}")
    if system.memory and method == "modes":
        raise ValueError(
            "response-spectrum analysis of a `system` with memory (frequency-dependent) terms "
            "by its modes is not available: its relaxation modes are not oscillators a "
            "spectrum describes; use method='random-vibration' (or 'auto')"
        )


def _by_equivalence(system, reader, r, length, combination, n_modes, storey_heights):
    """The random-vibration path (`specdyn._rsa_equivalence`)."""
    if combination != "cqc":
        raise ValueError(
            f"`combination` {combination!r} does not apply to the random-vibration path "
            "(memory terms): it gives the CQC-equivalent stationary RMS; use 'cqc'"
        )
    if n_modes is not None:
        raise ValueError("`n_modes` does not apply to the random-vibration path: the FRF holds all")
    zeta_s = equivalence.spectrum_damping(reader.ratios)
    to_model = 1.0 / _units.LENGTH_UNITS[length]
    maps = _quantity_maps(system, r, storey_heights)

    def sa_of(T):
        return spectrum_values(reader, T, np.full(T.shape, zeta_s)) * to_model

    combined, info = equivalence.equivalence(system, sa_of, reader.periods, zeta_s, r, maps)
    M, K = (
        np.asarray(x.toarray() if scipy.sparse.issparse(x) else x) for x in (system.M, system.K)
    )
    values, phi = scipy.linalg.eigh(K, M)  # the undamped modes, for reference
    elastic = values > 1e-9 * max(values.max(), 1.0)
    omega, phi = np.sqrt(values[elastic]), phi[:, elastic]
    share = (phi.T @ (M @ r)) ** 2 / float(r @ M @ r)
    periods = 2 * np.pi / omega
    try:
        sa = sa_of(periods)
    except ValueError:  # a mode outside a record's or a table's periods
        sa = np.full(omega.size, np.nan)
    for name, value in combined.items():
        combined[name] = np.float64(value) if np.ndim(value) == 0 else _frozen(value)
    info |= {
        "spectrum": reader.name,
        "rigid_sa": None,
        "modes_used": 0,
        "modes_available": int(omega.size),
        "participation_used": 1.0,
        "direction": _frozen(r),
        "length": length,
        "sa_units": f"{length}/s^2",
        "spectrum_damping": reader.ratios,
        "periods": "the undamped modes of (K, M), for reference",
    }
    return ResponseSpectrumAnalysis(
        _frozen(periods),
        _frozen(np.full(omega.size, np.nan)),
        _frozen(share),
        _frozen(sa),
        {},
        combined,
        None,
        "cqc",
        False,
        info,
    )


def _static(system: System, f: NDArray[np.float64]) -> NDArray[np.float64] | None:
    """K^-1 f (dense or sparse K); None when K is singular."""
    K = system.K
    try:
        if scipy.sparse.issparse(K):
            return scipy.sparse.linalg.splu(scipy.sparse.csc_matrix(K)).solve(f)
        return scipy.linalg.solve(K, f, assume_a="sym")
    except (RuntimeError, np.linalg.LinAlgError):
        return None


def _modal_basis(system: System, r: NDArray[np.float64]) -> _ModalBasis:
    M, K = system.M, system.K
    total = float(r @ (M @ r))
    if not total > 0:
        raise ValueError("`direction` is zero: no mass is moved by the ground")
    modes = system.modes
    factors, effective = system.participation(r)
    moved = modes.rigid & (np.abs(factors) > 1e-8 * np.sqrt(total))
    if np.any(moved):
        raise ValueError(
            f"`system` has {int(moved.sum())} rigid-body mode(s) that the ground moves in "
            "`direction`: a response spectrum does not apply to an unsupported structure"
        )
    elastic = ~modes.rigid
    if modes.classical:
        phi = modes.shapes[:, elastic]
        gamma = factors[elastic]
        omega = modes.omega[elastic]
        if np.any(modes.rigid) and not system.truncated:
            static = phi @ (gamma / omega**2)  # every mode: the elastic ones are the rest
        else:
            static = _static(system, M @ r)
        zeta = modes.zeta[elastic]
        return _ModalBasis(
            omega, zeta, (phi * gamma).T, None, effective[elastic] / total, static, omega.size
        )
    if system.truncated:
        raise ValueError(
            "`system` keeps only its lowest modes (modes=/cutoff=) and its damping is not "
            "classical in them: the complex modes need the full system"
        )
    return _complex_basis(system, r, M, K, total)


def _complex_basis(system, r, M, K, total) -> _ModalBasis:
    """The complex modes of the first-order form as oscillators: x = [u; v],
    x' = A x + [0; r] p with p = -a_g; each mode pair gives
    u = 2 Re(g) s' - 2 Re(g conj(lambda)) s, g = psi^u (Psi^-1 b), s the oscillator's."""
    n = system.n_dof
    if np.any(system.modes.rigid):
        raise ValueError(
            "`system` has rigid-body modes and non-classical damping: not available in a "
            "response-spectrum analysis"
        )
    A = np.asarray(system.state_matrices[0])
    values, vectors = scipy.linalg.eig(A)
    b = np.concatenate([np.zeros(n), r])
    beta = np.linalg.solve(vectors, b)
    scale = np.abs(values).max()
    upper = values.imag > 1e-12 * scale
    if np.count_nonzero(upper) != n:
        raise ValueError(
            f"`system` has {n - np.count_nonzero(upper)} over-damped mode(s) (real "
            "eigenvalues of the first-order form): a response spectrum describes oscillators "
            "only"
        )
    lam, psi, beta = values[upper], vectors[:n, upper], beta[upper]
    order = np.argsort(np.abs(lam), kind="stable")
    lam, psi, beta = lam[order], psi[:, order], beta[order]
    omega = np.abs(lam)
    zeta = -lam.real / omega
    g = psi * beta  # (n, m)
    a = (-2 * (g * np.conj(lam)).real).T
    velocity = (2 * omega * g.real).T
    static = _static(system, M @ r)
    participation = (a @ (K @ r)) / omega**2 / total
    return _ModalBasis(omega, zeta, a, velocity, participation, static, n)


def _quantity_maps(system: System, r: NDArray[np.float64], storey_heights) -> dict:
    """Each quantity as a map of displacement rows (k, n_dof) -> (k, ...)."""
    M, K = system.M, system.K
    n = system.n_dof
    if scipy.sparse.issparse(M):
        mass_solve = scipy.sparse.linalg.splu(scipy.sparse.csc_matrix(M)).solve
    else:
        factor = scipy.linalg.cho_factor(M)
        mass_solve = functools.partial(scipy.linalg.cho_solve, factor)
    base = K @ r

    def force(u):  # the elastic forces K u of each row (K symmetric)
        return np.asarray(K @ u.T).T

    maps: dict[str, Callable[[NDArray[np.float64]], NDArray[np.float64]]] = {
        "u": lambda u: u,
        "a_abs": lambda u: mass_solve(np.asarray(K @ u.T)).T,  # pseudo: M^-1 K u
        "base_shear": lambda u: u @ base,
    }
    if storey_heights is not None:
        h = check.as_finite_array(storey_heights, "storey_heights")
        h = np.broadcast_to(h, (n,)) if h.ndim == 0 else h
        if h.shape != (n,) or np.any(h <= 0):
            raise ValueError(
                f"`storey_heights` must be positive, one per dof ({n}) or one for all; got "
                f"shape {h.shape}"
            )
        z = np.cumsum(h)

        def drift(u):
            return np.diff(u, axis=-1, prepend=0.0)

        maps["drift"] = drift
        maps["drift_ratio"] = lambda u: drift(u) / h
        # storey i carries the forces of the floors j >= i
        maps["storey_shear"] = lambda u: np.cumsum(force(u)[..., ::-1], axis=-1)[..., ::-1]
        maps["overturning_moment"] = lambda u: force(u) @ z
    return maps


def _several_directions(
    system, pairs: Sequence, direction, options: dict, rule: str
) -> ResponseSpectrumAnalysis:
    check.check_choice(rule, "directional_combination", DIRECTIONAL_RULES)
    if direction is not None:
        raise ValueError("give `direction` inside the (direction, spectrum) pairs, not beside them")
    if not 1 <= len(pairs) <= 3 or not all(
        isinstance(p, (list, tuple)) and len(p) == 2 for p in pairs
    ):
        raise ValueError(
            "`spectrum` as a sequence must hold one to three (direction, spectrum) pairs"
        )
    parts = tuple(response_spectrum_analysis(system, s, d, **options) for d, s in pairs)
    combined = {}
    for name in parts[0].combined:
        values = np.abs(np.array([p.combined[name] for p in parts]))
        if rule == "srss":
            combined[name] = np.sqrt((values**2).sum(axis=0))
        else:
            weights = np.full((len(parts), len(parts)), 0.3) + 0.7 * np.eye(len(parts))
            combined[name] = np.tensordot(weights, values, axes=1).max(axis=0)
        if np.ndim(combined[name]) == 0:
            combined[name] = np.float64(combined[name])
        else:
            combined[name].setflags(write=False)
    first = parts[0]
    modal = {name: np.stack([p.modal[name] for p in parts]) for name in first.modal}
    residuals = [p.residual for p in parts if p.residual is not None]
    residual = None
    if len(residuals) == len(parts):
        residual = {name: np.stack([table[name] for table in residuals]) for name in modal}
    info = dict(first.info, directions=len(parts), directional_combination=rule)
    info.pop("direction")
    return ResponseSpectrumAnalysis(
        first.periods,
        first.damping,
        _frozen(np.stack([p.participation for p in parts])),
        _frozen(np.stack([p.sa for p in parts])),
        modal,
        combined,
        residual,
        first.combination,
        first.classical,
        info,
        parts,
    )
