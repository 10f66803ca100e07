"""D(s) and the surrogate's D_s(s) at complex s, and G(s) = D(s)^-1 - D_s(s)^-1 (see
`specdyn.sam.window`)."""

from __future__ import annotations

import numpy as np
import scipy.linalg

from specdyn._blas import matmul_new
from specdyn.memory import evaluate_terms
from specdyn.sam.laplace.bands import (
    CHECK_FRACTIONS,
    INTERPOLATION_RTOL,
    INTERPOLATION_STRIDE,
    _AliasGrid,
    _resonant_bands,
)
from specdyn.sam.laplace.inverse import invert_batched, invert_symmetric
from specdyn.sam.laplace.transforms import _LoadParts
from specdyn.system import System

#: The round-off of G = D^-1 - D_s^-1, relative to |D_s^-1|.
ROUNDOFF = 1e-13


def _frozen(value):
    """`value` with its arrays (also in tuples) made read-only."""
    if isinstance(value, np.ndarray):
        value.setflags(write=False)
    elif isinstance(value, tuple):
        for item in value:
            _frozen(item)
    return value


class _Model:
    """D(s) and the surrogate's D_s(s) at complex s, each from its own coefficients (kept in
    the plan cache for the system and time step, its arrays read-only):
    ``D(s) = sum_k A_k phi_k(s)`` over the functions phi = (s^2, s, 1, g_j(s) of the system's
    terms, then of the terms that the surrogate adds), assembled by one real product."""

    def __init__(self, system: System, base: System) -> None:
        M, C, K = system.dense("the dynamic stiffness")
        _, C_s, K_s = base.dense("the dynamic stiffness")
        self.M, self.static = M, K_s
        self.terms = list(system.memory)
        # the surrogate's own branches: after the system's rational terms (`surrogate`)
        kept = sum(term.rational for term in system.memory)
        self.added = list(base.memory)[kept:]
        n = M.shape[0]
        zero = np.zeros((n, n))
        exact = [M, C, K] + [term.stiffness for term in self.terms] + [zero] * len(self.added)
        shared = [term.stiffness if term.rational else zero for term in self.terms]
        approximate = [M, C_s, K_s] + shared + [term.stiffness for term in self.added]
        #: D and D_s exactly symmetric (M, C, K and every term's matrix): their inverses too,
        #: and only their upper triangles are made
        self.symmetric = all(np.array_equal(x, x.T) for x in exact + approximate)
        self.resonances = _natural_frequencies(system, base)
        # rows (D's entries, then D_s's), columns the functions phi
        rows, columns = np.triu_indices(n) if self.symmetric else np.indices((n, n))
        self.coefficients = np.stack(
            [
                np.stack([x[rows, columns].ravel() for x in matrices], 1)
                for matrices in (exact, approximate)
            ]
        ).reshape(-1, len(exact))
        # kept in the plan cache and shared between threads: only read
        _frozen((self.M, self.static, self.resonances, self.coefficients))

    def load(self, s, parts, block, off):
        """B(s) = F(s) + M v0 - D(0) u0 / s on band 0 at the bins s (`block` of them) from
        the load's parts (`load_parts`): (n, batch, bins)."""
        inverse = 1.0 / s
        rhs = np.zeros((parts.n, parts.batch, s.size), dtype=complex)
        for order, value in parts.varying:  # X s^(order - 2)
            rhs += (value[..., block] * inverse ** (2 - order)).transpose(1, 0, 2)
        for order, value in parts.steady:
            rhs += value[:, :, None] * inverse ** (2 - order)
        if off is not None:
            rhs = rhs + self.off_grid_force(s, off)[:, None]
        return rhs

    def load_parts(self, spectra, u0, v0) -> _LoadParts:
        """The parts of B(s) = (P_A - D0 u0) / s + P_B / s^2 + M v0 (+ knots between
        samples) that are the same on every alias band (`_LoadParts`), from the spectra
        P_A, P_B (each (batch, n, bins), or (batch, n) when the same at every bin)."""
        p_a, p_b = spectra
        static = (self.static @ u0.T).T  # (batch, n)
        batch = max(p_a.shape[0], p_b.shape[0], u0.shape[0], v0.shape[0])
        parts = _LoadParts(batch=batch, n=self.M.shape[0])
        if p_a.ndim == 2:
            parts.add(1, (p_a - static).T)
        else:
            parts.add(1, p_a - static[:, :, None])
        parts.add(0, p_b if p_b.ndim == 3 else p_b.T)
        parts.add(2, self.M @ v0.T)
        return parts

    @staticmethod
    def off_grid_force(s, off):
        """The transform of an exact load's knots between samples at s: (n, bins)."""
        times, jumps, turns = off
        phase = np.exp(-np.outer(times, s))  # (knots, bins)
        return (jumps @ phase) / s + (turns @ phase) / s**2

    def alias_grid(self, sigma, period, bins, omega_s, max_bands) -> _AliasGrid:
        """The coarse grid on which G of the alias bands is evaluated: every stride-th bin,
        the stride (a power of two) halved from INTERPOLATION_STRIDE until cubic
        interpolation matches G inside every segment (`_interpolates`), on the bands of `_resonant_bands` (+1, -1 and those near a natural frequency
        of D or D_s: a mode above the Nyquist frequency), up to `max_bands` pairs."""
        # at least 16 coarse points on a band (a short record has few bins)
        stride = 1 << max(min(INTERPOLATION_STRIDE, bins // 16), 1).bit_length() - 1
        bands = _resonant_bands(self.resonances, omega_s, max_bands)
        while stride > 1:
            grid = _AliasGrid(stride, bins, period)
            if all(self._interpolates(grid, sigma + 1j * m * omega_s) for m in bands):
                return grid
            stride //= 2
        return _AliasGrid(1, bins, period)

    def _interpolates(self, grid: _AliasGrid, shift) -> bool:
        """Whether cubic interpolation on `grid` matches G(s), s = shift + i w, at each of
        CHECK_FRACTIONS of every segment to INTERPOLATION_RTOL of G's size there (plus G's
        round-off: eps |D^-1|, where D and D_s agree G is that only, which no grid resolves
        and which does not count)."""
        exact = self.transfer(shift + 1j * grid.omega)
        size = np.abs(exact).max(initial=0.0)
        for x in CHECK_FRACTIONS:
            check, compliance = self.transfer_and_compliance(shift + 1j * grid.inside(x))
            noise = ROUNDOFF * np.abs(compliance).max(initial=0.0)
            error = np.abs(grid.at(exact, x) - check).max(initial=0.0)
            if not error <= INTERPOLATION_RTOL * size + noise:
                return False
        return True

    def stiffnesses(self, s):
        """D(s) and D_s(s), (2, n, n, bins) with the bins last; for symmetric ones their
        upper triangles, row by row (2, n (n + 1) / 2, bins)."""
        phi = np.empty((self.coefficients.shape[1], s.size), dtype=complex)
        phi[0], phi[1], phi[2] = s * s, s, 1.0
        phi[3:] = evaluate_terms(self.terms, s) + [term.g(s) for term in self.added]
        out = matmul_new(self.coefficients, phi, complex)
        n = self.M.shape[0]
        return out.reshape((2, -1, s.size) if self.symmetric else (2, n, n, s.size))

    def transfer(self, s):
        """G(s) = D(s)^-1 - D_s(s)^-1, (n, n, bins) with the bins last."""
        return self.transfer_and_compliance(s)[0]

    def transfer_and_compliance(self, s):
        """G(s) and D_s(s)^-1, each (n, n, bins)."""
        exact, approximate = self.stiffnesses(s)
        # D^-1 - D_s^-1 directly: its round-off is eps |D^-1|, small against the response
        # (which is what the remainder is added to) even where D and D_s are close
        if self.symmetric:
            compliance, transfer = (invert_symmetric(x) for x in (approximate, exact))
        else:
            compliance, transfer = (invert_batched(x) for x in (approximate, exact))
        transfer -= compliance
        return transfer, compliance


def _natural_frequencies(system: System, base: System):
    """Undamped natural frequencies (rad/s) that bound where D and D_s resonate: of M with
    the surrogate's static stiffness, with its memory terms at high frequency (a Maxwell
    branch: its spring), and with the system's terms at the sampling-independent
    high-frequency value |g(i w)| at w = the largest of these."""
    M, _, K = system.dense("the natural frequencies")
    _, _, K_s = base.dense("the natural frequencies")
    stiff = K_s + sum(
        (sum(w for w, _ in term.branches()) * term.stiffness for term in base.memory),
        np.zeros_like(K),
    )
    found = []
    for matrix in (K_s, stiff):
        values = scipy.linalg.eigvalsh((matrix + matrix.T) / 2, M)
        found.append(np.sqrt(np.maximum(values, 0.0)))
    top = max(float(found[-1].max(initial=0.0)), 1.0)
    values = evaluate_terms(system.memory, np.array([1j * top]))
    loaded = K + sum(
        (np.abs(g[0]) * term.stiffness for term, g in zip(system.memory, values)),
        np.zeros_like(K),
    )
    values = scipy.linalg.eigvalsh((loaded + loaded.T) / 2, M)
    found.append(np.sqrt(np.maximum(values, 0.0)))
    return np.concatenate(found)
