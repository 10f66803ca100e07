"""The resonant (mode, bin) pairs of the real normal modes, made once per grid.

A pair resonates when a characteristic value of its mode lies (nearly) on the unit circle
at the bin, ``mu w_n ~ 1`` (`specdyn.sam.plans`): there the split of the response into a
periodic part and a transient would cancel digits. The SAM then takes, at those pairs only
(`specdyn.sam.second_order`):

- the transient's DFT (eq. 45-46) without dividing by ``1 - mu w_n``, as the top-right
  block of ``[[w_n Phi, I], [0, I]]^N``, i.e. ``sum_{r<N} (w_n Phi)^r`` (`circle_sums`);
- the periodic part in the time domain: the exact response, from rest, of the mode to its
  bin's harmonic. The harmonic's drive over one step is ``g p z^r`` (z = exp(i w_n dt),
  p the mode's force spectrum at the bin, g the pair's `gains`: the trigonometric
  reading's integral of the harmonic, or the hold's ``Gamma0 - Gamma1 + Gamma1 / w_n``),
  so that the response is ``Re(p H_r)``, with H the response to the drive g, made once
  (`series`, times the bin's weight / N) when it is small enough to keep.

Everything here depends on the modes and the grid only; the cases' forces enter in
`specdyn.sam.second_order`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from specdyn.sam.formulas import transition_matrices

#: `ResonantPairs.series` is kept when it takes at most this many bytes (else each solve
#: propagates its pairs' states itself).
SERIES_BYTES = 2**24


@dataclass(frozen=True, eq=False)
class ResonantPairs:
    """The resonant pairs of a plan (see the module).

    Attributes
    ----------
    modes, bins : ndarray (pairs,)
        The pairs, in the order of ``np.nonzero(on_circle)``.
    gains : ndarray (pairs, 2), complex
        The state that the pair's harmonic drives over one step, per unit force spectrum.
    circle_sums : ndarray (pairs, 2, 2), complex
        ``sum_{r<N} (w_n Phi)^r`` of each pair's mode at its bin.
    steps : ndarray (pairs, 6, 6)
        The one-step matrices ``[[Phi, I, 0], [0, cos I, -sin I], [0, sin I, cos I]]`` of
        the states ``[x, Re G, Im G]``, ``G_r = g p z^r``.
    series : ndarray (pairs, 2, N), complex, or None
        ``H_r`` (q and q') times the bin's weight / N: the pair's time-domain response is
        ``Re(p H)`` (None when larger than SERIES_BYTES).
    """

    modes: NDArray[np.int64]
    bins: NDArray[np.int64]
    gains: NDArray[np.complex128]
    circle_sums: NDArray[np.complex128]
    steps: NDArray[np.float64]
    series: NDArray[np.complex128] | None


def resonant_pairs(on_circle, phi, omega_k, c, grid, gains) -> ResonantPairs:
    """The `ResonantPairs` of the pairs `on_circle` (m, bins) on `grid`, for modes of
    natural frequencies `omega_k` and damping `c`, with `phi` the four entries of their
    Phi over one step and `gains` (pairs, 2) their harmonic drives."""
    modes, bins = np.nonzero(on_circle)
    back, n = grid.back, grid.n
    p11, p12, p21, p22 = (entry[modes] for entry in phi)
    block = np.zeros((modes.size, 4, 4), dtype=complex)
    step_matrix = np.stack([np.stack([p11, p12], -1), np.stack([p21, p22], -1)], -2)
    block[:, :2, :2] = back[bins, None, None] * step_matrix
    block[:, :2, 2:] = block[:, 2:, 2:] = np.eye(2)
    circle_sums = np.linalg.matrix_power(block, n)[:, :2, 2:]
    angle = grid.omega[bins] * grid.dt
    cos, sin = np.cos(angle)[:, None, None], np.sin(angle)[:, None, None]
    eye = np.eye(2)
    steps = np.zeros((modes.size, 6, 6))
    steps[:, :2, :2] = transition_matrices(omega_k[modes], c[modes], grid.dt)
    steps[:, :2, 2:4] = eye
    steps[:, 2:4, 2:4], steps[:, 2:4, 4:] = cos * eye, -sin * eye
    steps[:, 4:, 2:4], steps[:, 4:, 4:] = sin * eye, cos * eye
    series = None
    if 2 * modes.size * n * 16 <= SERIES_BYTES:
        # the responses to the drives g (p = 1) and i g (p = i): Re(H) and Re(i H) = -Im(H)
        start = np.zeros((modes.size, 6, 2))
        start[:, 2:4, 0], start[:, 4:, 0] = gains.real, gains.imag
        start[:, 2:4, 1], start[:, 4:, 1] = -gains.imag, gains.real
        states = doubled_states(steps, start, n)[:, :2]  # (pairs, 2, 2, n)
        weight = (grid.weights[bins].real / n)[:, None, None]
        series = weight * (states[:, :, 0] - 1j * states[:, :, 1])
    pairs = ResonantPairs(modes, bins, gains, circle_sums, steps, series)
    for array in (modes, bins, gains, circle_sums, steps, series):
        if array is not None:
            array.setflags(write=False)
    return pairs


def doubled_states(step, start, n: int) -> NDArray[np.float64]:
    """States ``s_r = E^r s_0`` for r = 0..n-1, by doubling: ``s_{k..2k-1} = E^k
    s_{0..k-1}``, log2 n products of the small matrices. `step` (r, s, s), `start`
    (r, s, batch); returns (r, s, batch, n)."""
    states = np.empty(start.shape + (n,))
    states[..., 0] = start
    filled, power = 1, step
    while filled < n:
        count = min(filled, n - filled)
        states[..., filled : filled + count] = np.einsum(
            "rij,rjbk->ribk", power, states[..., :count]
        )
        filled += count
        power = power @ power
    return states
