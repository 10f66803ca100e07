"""Prony series fitted to measured moduli: `fit_prony` turns storage and loss moduli at
some frequencies into a static stiffness plus Maxwell terms (`PronyFit`, whose `terms` are
`specdyn.memory.Maxwell` memory terms of a System)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.optimize
from numpy.typing import ArrayLike, NDArray

from specdyn import _validation as check
from specdyn.memory import Maxwell, maxwell_sum


@dataclass(frozen=True)
class PronyFit:
    """A Prony series ``E(i w) = static + sum_i weights_i i w tau_i / (1 + i w tau_i)``.

    Attributes
    ----------
    static : float
        The relaxed (static) modulus.
    weights, taus : ndarrays (n_terms,)
        Non-negative Maxwell weights and their relaxation times (s); zero weights dropped.
    error : float
        The largest relative error ``|E_fit - E_data| / |E_data|`` over the data.

    Examples
    --------
    Made by `fit_prony`; a modulus that is one Maxwell term (tau = 0.1 s) is found again:

    >>> import numpy as np, specdyn as sd
    >>> w = np.geomspace(1.0, 100.0, 30)
    >>> E = 1.0 + 2.0 * (1j * w * 0.1) / (1 + 1j * w * 0.1)
    >>> fit = sd.fit_prony(w, E.real, E.imag)
    >>> round(fit.static, 9), bool(fit.error < 1e-9)
    (1.0, True)
    """

    static: float
    weights: NDArray[np.float64]
    taus: NDArray[np.float64]
    error: float

    def modulus(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """The fitted complex modulus.

        Parameters
        ----------
        omega : array_like
            Angular frequencies (rad/s).

        Returns
        -------
        ndarray of complex, the shape of `omega`
            ``E(i omega)``.

        Examples
        --------
        >>> import numpy as np, specdyn as sd
        >>> w = np.geomspace(1.0, 100.0, 30)
        >>> E = 1.0 + 2.0 * (1j * w * 0.1) / (1 + 1j * w * 0.1)
        >>> fit = sd.fit_prony(w, E.real, E.imag)
        >>> fit.modulus([10.0]).round(9)  # 1 + 2 i / (1 + i)
        array([2.+1.j])
        """
        return self.static + maxwell_sum(
            1j * np.asarray(omega, dtype=float), self.weights, self.taus
        )

    def terms(self, stiffness: ArrayLike) -> list[Maxwell]:
        """The Maxwell terms ``weights_i stiffness`` (add ``static * stiffness`` to K for the
        relaxed part).

        Parameters
        ----------
        stiffness : array_like (n, n)
            The stiffness pattern of a unit modulus.

        Returns
        -------
        list of Maxwell
            One term per relaxation time, for ``System(..., memory=...)``.

        Examples
        --------
        >>> import numpy as np, specdyn as sd
        >>> w = np.geomspace(1.0, 100.0, 30)
        >>> E = 1.0 + 2.0 * (1j * w * 0.1) / (1 + 1j * w * 0.1)
        >>> fit = sd.fit_prony(w, E.real, E.imag)
        >>> terms = fit.terms([[1.0]])
        >>> system = sd.System(1.0, 0.0, fit.static, memory=terms)
        >>> round(complex(system.dynamic_stiffness(10j)).real, 6)  # -w^2 + Re E(10 i)
        -98.0
        """
        pattern = np.asarray(stiffness, dtype=float)
        return [Maxwell(w * pattern, tau) for w, tau in zip(self.weights, self.taus)]


def fit_prony(
    omega: ArrayLike,
    storage: ArrayLike,
    loss: ArrayLike,
    *,
    terms_per_decade: float = 5.0,
) -> PronyFit:
    """Fit a Prony series to measured storage and loss moduli.

    Relaxation times are log-spaced (`terms_per_decade`) over the data's frequency range
    (one decade beyond each end); the static modulus and the Maxwell weights are the
    non-negative least-squares solution (`scipy.optimize.nnls`) of both moduli, each row
    weighted by 1 / abs(E(i w)) (a relative fit).

    Parameters
    ----------
    omega : array_like (k,)
        Positive angular frequencies (rad/s) of the measurements.
    storage, loss : array_like (k,)
        Storage modulus E' and loss modulus E'' at `omega` (a complex modulus E' + i E''
        split in two).
    terms_per_decade : float
        Density of the relaxation times.

    Returns
    -------
    PronyFit
        With ``error``, the fit's largest relative error on the data.

    Examples
    --------
    >>> import numpy as np, specdyn as sd
    >>> w = np.logspace(0, 2, 30)
    >>> exact = 2.0 + 3.0 * 1j * w * 0.05 / (1 + 1j * w * 0.05)
    >>> fit = sd.fit_prony(w, exact.real, exact.imag)
    >>> bool(fit.error < 0.01)
    True
    """
    w = check.as_finite_array(omega, "omega")
    e1 = check.as_finite_array(storage, "storage")
    e2 = check.as_finite_array(loss, "loss")
    if w.ndim != 1 or w.size < 2 or e1.shape != w.shape or e2.shape != w.shape:
        raise ValueError(
            "`omega`, `storage` and `loss` must be 1-D of one length (at least 2); got "
            f"{w.shape}, {e1.shape} and {e2.shape}"
        )
    if np.any(w <= 0):
        raise ValueError("`omega` must be positive (rad/s)")
    density = check.number(terms_per_decade, "terms_per_decade", low=0.0, low_open=True)
    low, high = np.log10(w.min()) - 1.0, np.log10(w.max()) + 1.0
    count = max(2, int(np.ceil((high - low) * density)) + 1)
    taus = 1.0 / np.logspace(low, high, count)
    wt = w[:, None] * taus[None, :]
    size = np.hypot(e1, e2)
    if np.any(size == 0):
        raise ValueError("`storage` and `loss` must not both be zero at a frequency")
    design = np.vstack(
        [
            np.column_stack([np.ones(w.size), wt**2 / (1 + wt**2)]) / size[:, None],
            np.column_stack([np.zeros(w.size), wt / (1 + wt**2)]) / size[:, None],
        ]
    )
    target = np.concatenate([e1 / size, e2 / size])
    solution, _ = scipy.optimize.nnls(design, target)
    keep = solution[1:] > 0
    fit = PronyFit(float(solution[0]), solution[1:][keep], taus[keep], 0.0)
    error = float(np.max(np.abs(fit.modulus(w) - (e1 + 1j * e2)) / size))
    return PronyFit(fit.static, fit.weights, fit.taus, error)
