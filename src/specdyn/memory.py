"""Frequency-dependent (memory) terms of a system: D(s) = s^2 M + s C + K + sum_j g_j(s) K_j.

Each term is a symmetric matrix K_j times a scalar function g_j of the Laplace variable s:

- `Maxwell`: g(s) = s tau / (1 + s tau), a spring in series with a dashpot (a Prony term);
- `Fractional`: g(s) = (s tau)^alpha, 0 < alpha < 1 (fractional Kelvin-Voigt terms);
- `Hysteretic`: a causal constant loss factor eta over a band, as a sum of Maxwell terms;
- `FrequencyDependent`: any causal g, a vectorised callable of complex s.

Maxwell and Hysteretic terms are *rational*: they have a finite state space (one internal
variable per Maxwell branch, ``tau z' = u - z``, branch force ``K_j (u - z)``) that the SAM's
complex modes and the matrix exponential solve exactly. Fractional and general terms are
not; the SAM solves them with a complex frequency (`specdyn.sam.window`).

`specdyn.prony` fits a Prony series (a static term plus Maxwell terms) to measured storage
and loss moduli.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.optimize
from numpy.typing import ArrayLike, NDArray

from specdyn import _validation as check

#: Hysteretic terms: Maxwell relaxation times per decade of the band, and decades added on
#: either side of it (the loss factor of a sum of Maxwell terms falls off at its ends).
HYSTERETIC_TERMS_PER_DECADE = 3
HYSTERETIC_MARGIN_DECADES = 1.0
#: A fitted Hysteretic term's loss factor must stay within this fraction of eta on its band.
HYSTERETIC_TOLERANCE = 0.1


class MemoryTerm:
    """A frequency-dependent term ``g(s) K_j`` of the dynamic stiffness (see the module)."""

    #: The kind of term, as error messages name it (``"Maxwell"``, ``"Fractional"``, ...).
    kind = "memory"
    #: Whether the term has a finite state space (a sum of Maxwell branches).
    rational = False

    def __init__(self, stiffness: ArrayLike) -> None:
        matrix = check.square_matrix(stiffness, f"{self.kind}: stiffness")
        check.check_symmetric(matrix, f"{self.kind}: stiffness")
        matrix.setflags(write=False)
        self.stiffness = matrix

    @property
    def g0(self) -> float:
        """g(0): the term's share of the static stiffness, ``D(0) = K + sum_j g_j(0) K_j``.

        Examples
        --------
        >>> import specdyn as sd
        >>> sd.Maxwell([[1.0]], tau=1.0).g0  # a dashpot at low frequency: no static share
        0.0
        """
        return 0.0

    def g(self, s: ArrayLike) -> NDArray[np.complex128]:
        """g at the complex values `s`.

        Parameters
        ----------
        s : array_like of complex
            Laplace variables.

        Returns
        -------
        ndarray of complex, the shape of `s`
            The values ``g(s)``.

        Raises
        ------
        ValueError
            If a user's function (`FrequencyDependent`) fails or gives NaN, inf or the
            wrong shape.

        Examples
        --------
        A Maxwell term, ``g(s) = s tau / (1 + s tau)``, at s = 0 and s = i / tau:

        >>> import specdyn as sd
        >>> sd.Maxwell([[1.0]], tau=1.0).g([0.0, 1j])
        array([0. +0.j , 0.5+0.5j])
        """
        raise NotImplementedError

    def branches(self) -> list[tuple[float, float]]:
        """(weight, tau) of the Maxwell branches ``g = sum weight s tau / (1 + s tau)``.

        Returns
        -------
        list of tuple of float
            One ``(weight, tau)`` per branch (a `Maxwell` term: one branch of weight 1).

        Raises
        ------
        TypeError
            For a term without a finite state space (`Fractional`, `FrequencyDependent`).

        Examples
        --------
        >>> import numpy as np, specdyn as sd
        >>> sd.Maxwell([[2.0]], tau=0.5).branches()
        [(1.0, 0.5)]
        >>> len(sd.Hysteretic(np.eye(1), eta=0.1, band=(1.0, 100.0)).branches())
        11
        """
        raise TypeError(f"a {self.kind} term has no finite state space")

    def __repr__(self) -> str:
        return f"{type(self).__name__}(n_dof={self.stiffness.shape[0]})"


class Maxwell(MemoryTerm):
    """A Maxwell (Prony) term: ``g(s) = s tau / (1 + s tau)``, a spring of stiffness K_j in
    series with a dashpot of relaxation time `tau` (s).

    At low frequency it is a dashpot ``s tau K_j``; at high frequency the spring K_j.

    Parameters
    ----------
    stiffness : array_like (n, n)
        K_j, symmetric (a damper between two dofs, a material's stiffness matrix).
    tau : float
        Relaxation time (s), > 0.

    Examples
    --------
    >>> import specdyn as sd
    >>> term = sd.Maxwell([[2.0]], tau=0.5)
    >>> complex(term.g(1j * 2.0))
    (0.5+0.5j)
    """

    kind = "Maxwell"
    rational = True

    def __init__(self, stiffness: ArrayLike, tau: float) -> None:
        super().__init__(stiffness)
        self.tau = check.number(tau, f"{self.kind}: tau", low=0.0, low_open=True)

    def g(self, s: ArrayLike) -> NDArray[np.complex128]:
        st = np.asarray(s, dtype=np.complex128) * self.tau
        return np.asarray(st / (1.0 + st), dtype=np.complex128)

    def branches(self) -> list[tuple[float, float]]:
        return [(1.0, self.tau)]

    def __repr__(self) -> str:
        return f"Maxwell(n_dof={self.stiffness.shape[0]}, tau={self.tau:g})"


class Fractional(MemoryTerm):
    """A fractional-derivative term: ``g(s) = (s tau)^alpha`` with 0 < alpha < 1 (principal
    branch): the fractional Kelvin-Voigt / Bagley-Torvik damper, whose loss factor
    ``tan(alpha pi / 2)`` is the same at every frequency.

    Parameters
    ----------
    stiffness : array_like (n, n)
        K_j, symmetric.
    tau : float
        Time scale (s), > 0.
    alpha : float
        Order of the derivative, 0 < alpha < 1.

    Examples
    --------
    >>> import specdyn as sd
    >>> term = sd.Fractional([[1.0]], tau=1.0, alpha=0.5)
    >>> complex(term.g(4.0)).real
    2.0
    """

    kind = "Fractional"

    def __init__(self, stiffness: ArrayLike, tau: float, alpha: float) -> None:
        super().__init__(stiffness)
        self.tau = check.number(tau, f"{self.kind}: tau", low=0.0, low_open=True)
        self.alpha = check.number(alpha, f"{self.kind}: alpha", low=0.0, low_open=True)
        if not self.alpha < 1.0:
            raise ValueError(f"`{self.kind}: alpha` must be in (0, 1); got {alpha!r}")

    def g(self, s: ArrayLike) -> NDArray[np.complex128]:
        st = np.asarray(s, dtype=np.complex128) * self.tau
        return np.asarray(st**self.alpha, dtype=np.complex128)

    def __repr__(self) -> str:
        return (
            f"Fractional(n_dof={self.stiffness.shape[0]}, tau={self.tau:g}, alpha={self.alpha:g})"
        )


class Hysteretic(MemoryTerm):
    """A causal constant loss factor `eta` over `band` = (w_lo, w_hi) rad/s.

    The textbook hysteretic damper ``K_j (1 + i eta sgn w)`` is not causal: its impulse
    response starts before the impulse (its loss does not vanish at w = 0 and has no
    Kramers-Kronig real part), so it has no initial-value problem to solve and is not
    offered for transients. This term is instead a sum of Maxwell terms on log-spaced
    relaxation times whose non-negative weights (`scipy.optimize.nnls`) make
    ``Im g(i w) = eta`` across the band, within `HYSTERETIC_TOLERANCE` (checked); its real
    part is the Kramers-Kronig one that comes with it (0 at w = 0, rising about
    ``2 eta / pi`` per e-fold of frequency across the band). ``fit_error`` is the largest
    relative deviation of the loss factor from `eta` on the band.

    Parameters
    ----------
    stiffness : array_like (n, n)
        K_j, symmetric.
    eta : float
        The loss factor, > 0.
    band : tuple of float
        (w_lo, w_hi) in rad/s, 0 < w_lo < w_hi.

    Examples
    --------
    >>> import numpy as np, specdyn as sd
    >>> term = sd.Hysteretic(np.eye(2), eta=0.1, band=(1.0, 100.0))
    >>> loss = term.g(1j * np.geomspace(1.0, 100.0, 50)).imag
    >>> bool(np.all(abs(loss / 0.1 - 1) < 0.1))
    True
    """

    kind = "Hysteretic"
    rational = True

    def __init__(self, stiffness: ArrayLike, eta: float, band: tuple[float, float]) -> None:
        super().__init__(stiffness)
        self.eta = check.number(eta, f"{self.kind}: eta", low=0.0, low_open=True)
        try:
            low, high = (float(x) for x in band)
        except (TypeError, ValueError):
            raise ValueError(
                f"`{self.kind}: band` must be two frequencies (w_lo, w_hi) in rad/s; got {band!r}"
            ) from None
        if not (np.isfinite(low) and np.isfinite(high) and 0.0 < low < high):
            raise ValueError(
                f"`{self.kind}: band` must be (w_lo, w_hi) with 0 < w_lo < w_hi; got {band!r}"
            )
        self.band = (low, high)
        self.weights, self.taus, self.fit_error = _constant_loss_fit(self.eta, low, high)
        if not self.fit_error <= HYSTERETIC_TOLERANCE:  # pragma: no cover - a fit defect
            raise ValueError(f"`{self.kind}`: the loss-factor fit is off by {self.fit_error:.3g}")

    def g(self, s: ArrayLike) -> NDArray[np.complex128]:
        return maxwell_sum(s, self.weights, self.taus)

    def branches(self) -> list[tuple[float, float]]:
        return [(float(w), float(tau)) for w, tau in zip(self.weights, self.taus) if w > 0]

    def __repr__(self) -> str:
        low, high = self.band
        return (
            f"Hysteretic(n_dof={self.stiffness.shape[0]}, eta={self.eta:g}, "
            f"band=({low:g}, {high:g}), maxwell_terms={len(self.branches())})"
        )


class FrequencyDependent(MemoryTerm):
    """Any causal term ``g(s) K_j``.

    Parameters
    ----------
    stiffness : array_like (n, n)
        K_j, symmetric.
    g : callable
        ``g(s) -> values``, vectorised over an array of complex s (one value per s),
        analytic for Re s > 0 and real on the real axis.
    g0 : float
        g(0), the term's share of the static stiffness. Checked against g when the system
        is solved (`check_g0`: g at small real s extrapolated to 0, a branch point at 0
        included): a ValueError naming `g0` if they disagree by more than 1e-6 of the
        term's size.

    Examples
    --------
    A viscous dashpot C2 given as a frequency-dependent term:

    >>> import numpy as np, specdyn as sd
    >>> term = sd.FrequencyDependent(np.eye(2), lambda s: s, 0.0)
    >>> complex(term.g(np.array([2j]))[0])
    2j
    """

    kind = "FrequencyDependent"

    def __init__(self, stiffness: ArrayLike, g: Callable, g0: float) -> None:
        super().__init__(stiffness)
        if not callable(g):
            raise TypeError(f"`{self.kind}: g` must be a callable of complex s; got {g!r}")
        self._g = g
        self._g0 = check.number(g0, f"{self.kind}: g0", low=-np.inf)

    @property
    def g0(self) -> float:
        """g(0) as given: the term's share of the static stiffness.

        Examples
        --------
        >>> import numpy as np, specdyn as sd
        >>> sd.FrequencyDependent(np.eye(1), lambda s: 1.0 + s, 1.0).g0
        1.0
        """
        return self._g0

    def g(self, s: ArrayLike) -> NDArray[np.complex128]:
        s = np.asarray(s, dtype=complex)
        try:
            values = np.asarray(self._g(s), dtype=complex)
        except Exception as exc:  # the user's function: say which term failed
            raise ValueError(f"`{self.kind}: g` failed at complex s: {exc}") from None
        if values.shape != s.shape:
            raise ValueError(
                f"`{self.kind}: g` returned shape {values.shape} for s of shape {s.shape}; "
                "it must be vectorised (one value per s)"
            )
        if not np.all(np.isfinite(values)):
            bad = s[~np.isfinite(values)].ravel()[0]
            raise ValueError(f"`{self.kind}: g` returned NaN or inf at s = {bad:.6g}")
        return values


# the subclasses' g and branches say what the base class's say
for _term in (Maxwell, Fractional, Hysteretic, FrequencyDependent):
    _term.g.__doc__ = MemoryTerm.g.__doc__
for _term in (Maxwell, Hysteretic):
    _term.branches.__doc__ = MemoryTerm.branches.__doc__


def _constant_loss_fit(eta: float, low: float, high: float):
    """Weights (>= 0) and taus of Maxwell terms with ``Im g(i w) = eta`` on [low, high]."""
    decades = np.log10(high / low) + 2 * HYSTERETIC_MARGIN_DECADES
    count = max(4, int(np.ceil(decades * HYSTERETIC_TERMS_PER_DECADE)) + 1)
    omega_terms = np.logspace(
        np.log10(low) - HYSTERETIC_MARGIN_DECADES, np.log10(high) + HYSTERETIC_MARGIN_DECADES, count
    )
    taus = 1.0 / omega_terms
    w = np.logspace(np.log10(low), np.log10(high), 20 * count)
    wt = w[:, None] * taus[None, :]
    loss = wt / (1.0 + wt**2)  # Im of i w tau / (1 + i w tau)
    weights, _ = scipy.optimize.nnls(loss, np.full(w.size, eta))
    error = float(np.abs(loss @ weights / eta - 1.0).max())
    return weights, taus, error


# ---------------------------------------------------------------------------------------
# Fitting measured moduli
# ---------------------------------------------------------------------------------------


# ---------------------------------------------------------------------------------------
# The terms of a system
# ---------------------------------------------------------------------------------------


def checked_terms(memory, n_dof: int) -> tuple[MemoryTerm, ...]:
    """The `memory` argument of a System as a tuple of terms of the right size."""
    if memory is None:
        return ()
    if isinstance(memory, MemoryTerm):
        memory = [memory]
    terms = tuple(memory)
    for j, term in enumerate(terms):
        if not isinstance(term, MemoryTerm):
            raise TypeError(
                f"`memory[{j}]` must be a specdyn memory term (Maxwell, Fractional, "
                f"Hysteretic, FrequencyDependent); got {type(term).__name__}"
            )
        if term.stiffness.shape != (n_dof, n_dof):
            raise ValueError(
                f"`memory[{j}]` ({term.kind}) has a stiffness of shape {term.stiffness.shape}; "
                f"expected ({n_dof}, {n_dof}) from M"
            )
    return terms


#: `check_g0`: g is compared with g0 at the real s = w_s 10^-k, k in G0_DECADES
#: (w_s = 2 pi / dt), extrapolated to s = 0 from its last three (Aitken's: exact for
#: g(0) + A s^p, which a branch point at 0 such as (s tau)^alpha gives); g0 is accepted
#: within G0_RTOL of the term's size plus twice the extrapolation's own uncertainty (its
#: change from the three points before).
G0_DECADES = (3, 15)
G0_RTOL = 1e-6


def check_g0(term: MemoryTerm, omega_s: float) -> None:
    """Raise ValueError if a `FrequencyDependent` term's g0 disagrees with its g at small
    real s (see `G0_DECADES`; `omega_s` the sampling frequency, rad/s); other terms' g0 is
    exact by construction."""
    if not isinstance(term, FrequencyDependent):
        return
    s = omega_s * 10.0 ** -np.arange(G0_DECADES[0], G0_DECADES[1] + 1.0, 3.0)
    values = term.g(s.astype(complex)).real
    typical = term.g(1j * omega_s * np.geomspace(1e-3, 0.5, 8))
    size = max(abs(term.g0), float(np.abs(typical).max()), float(np.abs(values).max()))
    floor = G0_RTOL * size
    limit, previous = _extrapolated(values[-3:], floor), _extrapolated(values[-4:-1], floor)
    if abs(limit - term.g0) <= floor + 2 * abs(limit - previous):
        return
    raise ValueError(
        f"`{term.kind}: g0` = {term.g0:.6g} disagrees with g at small real s: "
        f"g({s[-1]:.3g}) = {values[-1]:.6g}, g(s) -> {limit:.6g} as s -> 0 (g compared at "
        f"s = 1e-3 .. 1e-15 times 2 pi / dt, to {G0_RTOL:g} of the term's size); "
        "give g0 = g(0)"
    )


def _extrapolated(values, floor):
    """g(0) from g at three s falling by equal factors (Aitken's delta-squared): exact for
    g(0) + A s^p; the last value where g no longer changes or does not converge."""
    first, middle, last = values
    step, before = last - middle, middle - first
    if abs(step) <= floor or abs(step) >= abs(before):
        return float(last)
    return float(last - step * step / (step - before))


def maxwell_sum(s: ArrayLike, weights, taus) -> NDArray[np.complex128]:
    """``sum_b weights_b s taus_b / (1 + s taus_b)`` at each s: Maxwell branches' g."""
    s = np.asarray(s, dtype=complex)
    total = np.zeros(s.shape, dtype=complex)
    for weight, tau in zip(np.ravel(weights), np.ravel(taus)):
        st = s * tau
        st /= 1.0 + st
        st *= weight
        total += st
    return total


def evaluate_terms(terms, s: NDArray[np.complex128]) -> list[NDArray[np.complex128]]:
    """g_j(s) of each term, each checked (shape and finite values), naming the term."""
    values = []
    for j, term in enumerate(terms):
        try:
            values.append(term.g(s))
        except ValueError as exc:
            raise ValueError(f"`memory[{j}]`: {exc}") from None
    return values


@dataclass(frozen=True)
class Branches:
    """The Maxwell branches of the rational terms, each reduced to the range of its
    stiffness: ``S_b = V_b diag(k_b) V_b^T`` with internal variables ``y_b`` (rank r_b),
    ``tau_b y_b' = V_b^T u - y_b`` and branch force ``V_b diag(k_b) (V_b^T u - y_b)``."""

    vectors: tuple[NDArray[np.float64], ...]  # V_b (n, r_b)
    stiffness: tuple[NDArray[np.float64], ...]  # k_b (r_b,)
    taus: tuple[float, ...]

    @property
    def size(self) -> int:
        return sum(v.shape[1] for v in self.vectors)

    def assembled(self, stiffness: NDArray[np.float64]):
        """The branches' terms of the first-order form on top of `stiffness` (n, n):
        ``stiffness + sum_b S_b``, the coupling ``[V_b diag(k_b)]_b`` (n, r) of the internal
        variables into the force, ``[V_b^T]_b`` (r, n) and the rates ``1 / tau_b`` (r,)."""
        n = stiffness.shape[0]
        total = stiffness.copy()
        for vectors, k in zip(self.vectors, self.stiffness):
            total += (vectors * k) @ vectors.T
        couple = np.hstack(
            [np.zeros((n, 0))] + [v * k for v, k in zip(self.vectors, self.stiffness)]
        )
        internal = np.vstack([np.zeros((0, n))] + [v.T for v in self.vectors])
        rates = np.concatenate(
            [np.zeros(0)]
            + [np.full(k.size, 1.0 / tau) for k, tau in zip(self.stiffness, self.taus)]
        )
        return total, couple, internal, rates


def rational_branches(terms, basis: NDArray[np.float64] | None = None) -> Branches:
    """The Maxwell branches of the rational `terms`, in physical coordinates, or in the
    coordinates q of ``u = basis q`` (then ``V_b`` is (e, r_b))."""
    vectors, stiffness, taus = [], [], []
    for term in terms:
        if not term.rational:
            continue
        matrix = term.stiffness if basis is None else basis.T @ term.stiffness @ basis
        values, shapes = np.linalg.eigh((matrix + matrix.T) / 2)
        scale = np.abs(values).max(initial=0.0)
        keep = np.abs(values) > 1e-12 * scale
        if not keep.any():
            continue
        for weight, tau in term.branches():
            vectors.append(shapes[:, keep])
            stiffness.append(weight * values[keep])
            taus.append(tau)
    return Branches(tuple(vectors), tuple(stiffness), tuple(taus))
