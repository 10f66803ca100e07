"""Storey quantities of a building under a ground motion: drifts, shears, overturning moments.

The building is a chain of floors, one horizontal dof per floor, numbered from the bottom
(dof 1, floor 1, just above the ground) to the top, solved relative to the ground
(``f = -M r a_g``). With storey heights ``h_i`` (storey i between floor i - 1 and floor i,
floor 0 the ground) and floor elevations ``H_i = h_1 + ... + h_i``:

- drift ``d_i = u_i - u_{i-1}`` (``u_0 = 0``), drift ratio ``d_i / h_i``;
- storey shear ``V_i = sum_{j >= i} (K u + C v)_j``: the forces that the springs and
  dashpots of the floors from i up carry, which for a shear building are those of storey i
  alone (``k_i d_i + c_i d_i'``), and under the ground motion equal the inertial forces of
  the floors above, ``-sum_{j >= i} (M a_abs)_j`` (equilibrium of the part above storey i);
- overturning moment at the base of storey i (at elevation ``H_{i-1}``)
  ``O_i = sum_{j >= i} F_j (H_j - H_{i-1}) = sum_{k >= i} V_k h_k``, with F the inertial
  forces; ``O_1`` is the moment at the base;
- absolute floor accelerations ``a_abs = a + r a_g``.

All of them are linear in the state, so that their peaks are exact between samples like the
response's (`specdyn.response_peaks`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from specdyn import _validation as check
from specdyn.refined_peaks import RefinedBetween, polynomial_peaks, read_on
from specdyn.response import Response
from specdyn.response_peaks import (
    SAMPLED_METHODS,
    BetweenSamples,
    at_least_the_samples,
    continuous_peaks,
    output_matrices,
)

#: The storey quantities, in the order of the files and tables.
STOREY_QUANTITIES = ("drift", "drift_ratio", "shear", "overturning", "a_abs")


@dataclass(frozen=True, repr=False)
class StoreyResponse:
    """Histories of a building's storey quantities and their peaks.

    Attributes
    ----------
    t : ndarray (n_t,)
        The times.
    heights : ndarray (n,)
        Storey heights h_1..h_n (bottom to top).
    drift, drift_ratio, shear, overturning : ndarray (n, n_t)
        Storey drifts, drift ratios, storey shears and overturning moments at the base of
        each storey (row 0: the base), see the module's notes.
    a_abs : ndarray (n, n_t)
        Absolute floor accelerations.
    response : Response
        The response they come from (with its ground motion).

    Examples
    --------
    >>> import numpy as np, specdyn as sd
    >>> building = sd.System.shear_building([1.0, 1.0], [200.0, 100.0], damping=0.05)
    >>> t = 0.01 * np.arange(400)
    >>> ag = np.sin(5.0 * t)
    >>> res = sd.solve(building, t, -building.M @ np.ones((2, 1)) * ag, method="modal")
    >>> storeys = sd.storey_response(res, [3.0, 3.0], ag)
    >>> storeys.shear.shape, storeys.peaks("overturning").shape
    ((2, 400), (2,))
    """

    t: NDArray[np.float64]
    heights: NDArray[np.float64]
    drift: NDArray[np.float64]
    drift_ratio: NDArray[np.float64]
    shear: NDArray[np.float64]
    overturning: NDArray[np.float64]
    a_abs: NDArray[np.float64]
    response: Response

    def __post_init__(self) -> None:
        for name in ("heights", "drift", "drift_ratio", "shear", "overturning", "a_abs"):
            getattr(self, name).setflags(write=False)

    def history(self, quantity: str) -> NDArray[np.float64]:
        """The samples of one of `STOREY_QUANTITIES`.

        Parameters
        ----------
        quantity : str
            ``"drift"``, ``"drift_ratio"``, ``"shear"``, ``"overturning"`` or ``"a_abs"``.

        Returns
        -------
        ndarray (n, n_t)
            One row per storey, bottom to top.

        Raises
        ------
        ValueError
            For an unknown quantity.

        Examples
        --------
        The base shear balances the floors' inertia forces, ``V_1 = -sum m_i a_abs,i``:

        >>> import numpy as np, specdyn as sd
        >>> building = sd.System.shear_building([1.0, 1.0], [200.0, 100.0], damping=0.05)
        >>> t = 0.01 * np.arange(400)
        >>> ag = np.sin(5.0 * t)
        >>> res = sd.solve(building, t, -building.M @ np.ones((2, 1)) * ag, method="modal")
        >>> storeys = sd.storey_response(res, [3.0, 3.0], ag)
        >>> inertia = building.M @ storeys.history("a_abs")
        >>> bool(np.allclose(storeys.history("shear")[0], -inertia.sum(axis=0)))
        True
        """
        check.check_choice(quantity, "quantity", STOREY_QUANTITIES)
        return getattr(self, quantity)

    def peaks(self, quantity: str, *, samples_only: bool = False) -> NDArray[np.float64]:
        """The peak absolute value of each storey of `quantity` over the continuous response.

        Parameters
        ----------
        quantity : str
            One of `STOREY_QUANTITIES`.
        samples_only : bool
            The largest ``|value|`` at the samples only.

        Returns
        -------
        ndarray (n,)
            The peak of each storey, bottom to top.

        Raises
        ------
        ValueError
            For an unknown quantity, or a response that cannot be continued between
            samples (see `Response.peaks`) unless `samples_only`.

        Examples
        --------
        The peaks between samples are at least the samples' largest values:

        >>> import numpy as np, specdyn as sd
        >>> building = sd.System.shear_building([1.0, 1.0], [200.0, 100.0], damping=0.05)
        >>> t = 0.01 * np.arange(400)
        >>> ag = np.sin(5.0 * t)
        >>> res = sd.solve(building, t, -building.M @ np.ones((2, 1)) * ag, method="modal")
        >>> storeys = sd.storey_response(res, [3.0, 3.0], ag)
        >>> peaks = storeys.peaks("drift")
        >>> peaks.shape, bool(np.all(peaks >= storeys.peaks("drift", samples_only=True)))
        ((2,), True)
        """
        return self._peaks_and_times(quantity, samples_only)[0]

    def peak_times(self, quantity: str, *, samples_only: bool = False) -> NDArray[np.float64]:
        """The first times of `peaks`.

        Parameters
        ----------
        quantity : str
            One of `STOREY_QUANTITIES`.
        samples_only : bool
            The time of the largest sample.

        Returns
        -------
        ndarray (n,)
            Times (s) of the peaks, one per storey.

        Raises
        ------
        ValueError
            As for `peaks`.

        Examples
        --------
        >>> import numpy as np, specdyn as sd
        >>> building = sd.System.shear_building([1.0, 1.0], [200.0, 100.0], damping=0.05)
        >>> t = 0.01 * np.arange(400)
        >>> ag = np.sin(5.0 * t)
        >>> res = sd.solve(building, t, -building.M @ np.ones((2, 1)) * ag, method="modal")
        >>> storeys = sd.storey_response(res, [3.0, 3.0], ag)
        >>> times = storeys.peak_times("drift")
        >>> peaks = storeys.peaks("drift")
        >>> bool(np.all((t[0] <= times) & (times <= t[-1])))
        True
        """
        return self._peaks_and_times(quantity, samples_only)[1]

    def _peaks_and_times(self, quantity: str, samples_only: bool):
        values = self.history(quantity)
        key = (quantity, bool(samples_only))
        cache = self.__dict__.setdefault("_cached_peaks", {})
        if key in cache:
            return cache[key]
        response = self.response
        between = response.between
        if samples_only or (between is None and response.method in SAMPLED_METHODS):
            size = np.abs(values)
            found = (size.max(axis=-1), self.t[size.argmax(axis=-1)])
        elif isinstance(between, RefinedBetween) and response.info.get("ground") is not None:
            # no finite state: the same storeys of the response on a finer grid
            ag, direction = response.info["ground"]
            fine = between.fine_response()
            ag_fine = read_on(fine.t, self.t, np.asarray(ag)[None], between.interpolation)[0]
            fine_storeys = storey_response(
                fine, self.heights, ag_fine, direction, system=between.system
            )
            peaks, times, _ = polynomial_peaks(
                fine.t, fine_storeys.history(quantity), between.per_step
            )
            found = at_least_the_samples(peaks, times, values, self.t)
        elif not isinstance(between, BetweenSamples):
            response.peaks("u")  # raises, saying why
            raise ValueError(f"no exact peaks between samples of {quantity!r} for this response")
        else:
            E = storey_matrices(between.system, self.heights)[quantity]
            D = np.zeros((E.shape[0], between.system.n_dof))
            if quantity == "a_abs":  # a truncated model's has a force term
                E, D = output_matrices(between.system, "a_abs")
            found = continuous_peaks(between, np.asarray(response.u), np.asarray(response.v), E, D)
            found = at_least_the_samples(*found, values, self.t)
        for array in found:
            array.setflags(write=False)
        cache[key] = found
        return found

    def __repr__(self) -> str:
        return f"StoreyResponse(storeys={self.heights.size}, n_t={self.t.size})"


def storey_matrices(system, heights: NDArray[np.float64]) -> dict[str, NDArray[np.float64]]:
    """E of ``y = E x`` for each storey quantity of a ground-motion response, x the state of
    `specdyn.peak_forms.output_matrices` (``[u; v]``, with memory terms ``[u; v; y]``).
    With memory terms the shears are those of equilibrium, ``-sum_{j >= i} (M a_abs)_j``
    (the memory forces too), as their histories."""
    n = system.n_dof
    M, C, K = system.dense("storey quantities")
    E_u, E_v = output_matrices(system, "u")[0], output_matrices(system, "v")[0]
    E_abs = output_matrices(system, "a_abs")[0]
    difference = np.eye(n) - np.eye(n, k=-1)
    above = np.triu(np.ones((n, n)))  # row i: floors j >= i
    shear = -above @ M @ E_abs if system.memory else above @ (K @ E_u + C @ E_v)
    lever = above * heights[None, :]  # O_i = sum_{k >= i} h_k V_k
    return {
        "drift": difference @ E_u,
        "drift_ratio": (difference / heights[:, None]) @ E_u,
        "shear": shear,
        "overturning": lever @ shear,
        "a_abs": E_abs,
    }


def storey_response(
    response: Response,
    storey_heights: ArrayLike,
    ag: ArrayLike | None = None,
    direction: ArrayLike | None = None,
    *,
    system: Any = None,
) -> StoreyResponse:
    """Drifts, drift ratios, storey shears, overturning moments and absolute floor
    accelerations of a building under a ground motion.

    Parameters
    ----------
    response : Response
        The response relative to the ground of every dof (one horizontal dof per floor,
        bottom to top), one load case, solved for ``f = -M r ag``.
    storey_heights : array_like (n,)
        Storey heights h_1..h_n, positive (storey i between floor i - 1 and floor i).
    ag : array_like (n_t,), optional
        The ground acceleration at ``response.t`` (not needed if the response knows it:
        `Response.with_ground`).
    direction : array_like (n,), optional
        The influence vector r (ones by default).
    system : System, optional
        The system solved (taken from the response when it came from `specdyn.solve`).

    Returns
    -------
    StoreyResponse
        The storeys' histories (row 0: the bottom storey) and their peaks.

    Raises
    ------
    ValueError
        If the response is a batch or holds some dofs only, the heights are not n positive
        numbers, the ground motion is missing or is not the response's, or the system
        cannot be found.

    Notes
    -----
    ``shear`` is ``sum_{j >= i} (K u + C v)_j``, the storey's spring and dashpot forces;
    for a system with memory terms, whose forces are not in K u + C v, it is
    ``-sum_{j >= i} (M a_abs)_j`` (the same under a ground motion without them).

    Examples
    --------
    >>> import numpy as np, specdyn as sd
    >>> building = sd.System.shear_building([1.0, 1.0], [200.0, 100.0])
    >>> t = 0.01 * np.arange(200)
    >>> ag = np.where(t < 0.5, 1.0, 0.0)
    >>> res = sd.solve(building, t, -building.M @ np.ones((2, 1)) * ag, method="modal")
    >>> storeys = sd.storey_response(res, [4.0, 3.0], ag)
    >>> bool(np.allclose(storeys.overturning[0], 4.0 * storeys.shear[0] + 3.0 * storeys.shear[1]))
    True
    """
    if not isinstance(response, Response):
        raise TypeError(f"`response` must be a specdyn.Response; got {type(response).__name__}")
    if response.batch is not None:
        raise ValueError("`response` is a batch: give one case (response.case(b))")
    if system is None:
        system = getattr(response.between, "system", None)  # BetweenSamples, RefinedBetween
        if system is None:
            raise ValueError(
                "`system` is needed: this response does not carry it (give system=...)"
            )
    n = system.n_dof
    if response.u.shape[0] != n:
        raise ValueError(
            f"`response` holds {response.u.shape[0]} dofs; the storeys need every one of "
            f"the {n} (solve without `dofs=`)"
        )
    heights = check.as_finite_array(storey_heights, "storey_heights", copy=True)
    if heights.shape != (n,) or not np.all(heights > 0):
        raise ValueError(
            f"`storey_heights` must be {n} positive numbers (one per storey); got "
            f"{heights.tolist() if heights.size <= 8 else heights.shape}"
        )
    if ag is not None:
        response = response.with_ground(ag, direction)
    elif response.info.get("ground") is None:
        raise ValueError("`ag` is needed: the ground acceleration the response was solved for")
    u, v = np.asarray(response.u), np.asarray(response.v)
    a_abs = response.history("a_abs")
    if system.memory:
        shear = -np.triu(np.ones((n, n))) @ (system.dense("storey shears")[0] @ a_abs)
    else:
        M, C, K = system.dense("storey shears")
        shear = np.triu(np.ones((n, n))) @ (K @ u + C @ v)
    drift = np.diff(u, axis=0, prepend=0.0)
    overturning = (np.triu(np.ones((n, n))) * heights[None, :]) @ shear
    return StoreyResponse(
        t=response.t,
        heights=heights,
        drift=drift,
        drift_ratio=drift / heights[:, None],
        shear=shear,
        overturning=overturning,
        a_abs=np.array(a_abs),
        response=response,
    )
