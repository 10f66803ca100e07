"""A `specdyn.frame.Frame`'s dynamic stiffness D(s) assembled at many s at once, and the
solves ``D(s)^-1 F`` that its receptance and its time response need.

D(s) on the free dofs is a sum of constant matrices times scalar functions of s: each
distinct member's functions f_k(s) (`specdyn.elements`: members of equal properties share
them) and s^2, s, 1 for the lumped masses, dashpots and springs. `Assembly` keeps that sum
as one real matrix, ``entries = phi(s) @ coefficients`` over D's nonzero entries only, so
that D at every s is one product (no Python loop over frequencies or members).

The solves take the load columns only (``D^-1 F``, never the inverse): batched dense LAPACK
calls over stacks of s for a small or densely coupled frame, and for a large one LAPACK's
banded LU with partial pivoting (``zgbsv``) on the dofs renumbered by reverse Cuthill-McKee
(a frame of s storeys and b bays has a band of about 3 (b + 1) dofs), one s at a time.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg.lapack
import scipy.sparse
import scipy.sparse.csgraph
from numpy.typing import NDArray

#: A `specdyn.frame.Frame` (not imported: the frame imports this module).
Frame = Any

#: The banded solver is used from BANDED_MIN_DOFS dofs on, when the band (3 b + 1 rows of
#: LAPACK's storage) is narrower than BANDED_MAX_FRACTION of n; else batched dense solves.
BANDED_MIN_DOFS = 48
BANDED_MAX_FRACTION = 0.5
#: Dense assembly and solves take about this many matrix entries at a time (all the s of a
#: block in one batched LAPACK call).
DENSE_BLOCK = 2**21


@dataclass(frozen=True)
class Assembly:
    """D(s) of a frame on its free dofs as ``phi(s) @ coefficients`` (see the module).

    Attributes
    ----------
    n : int
        The number of free dofs.
    elements : tuple
        The distinct elements (members' and throw-off members'), whose functions are the
        first columns of phi, in turn; then s^2, s and 1.
    coefficients : ndarray (n_phi, nnz)
        Each function's share of each nonzero entry of D.
    rows, columns : ndarray (nnz,)
        The entries' places in D.
    order : ndarray (n,)
        Reverse Cuthill-McKee: D[order][:, order] is banded, ``bandwidth`` wide.
    bandwidth : int
    """

    n: int
    elements: tuple
    coefficients: NDArray[np.float64]
    rows: NDArray[np.int64]
    columns: NDArray[np.int64]
    order: NDArray[np.int64]
    bandwidth: int

    def functions(self, s: NDArray[Any]) -> NDArray[np.complex128]:
        """phi(s): (k, n_phi)."""
        parts = [np.atleast_2d(element.functions(s)) for element in self.elements]
        parts += [s * s, s, np.ones_like(s)]
        return np.vstack(parts).T

    def entries(self, s: NDArray[Any]) -> NDArray[np.complex128]:
        """D's nonzero entries at each s: (k, nnz)."""
        phi = self.functions(s)
        out = phi.real @ self.coefficients + 1j * (phi.imag @ self.coefficients)
        return out

    def dense(self, s: NDArray[Any]) -> NDArray[np.complex128]:
        """D(s): (k, n, n)."""
        out = np.zeros((s.size, self.n, self.n), dtype=complex)
        out[:, self.rows, self.columns] = self.entries(s)
        return out

    @property
    def banded(self) -> bool:
        """Whether `solve` takes the banded path (see BANDED_MIN_DOFS)."""
        return self.n >= BANDED_MIN_DOFS and 3 * self.bandwidth + 1 < BANDED_MAX_FRACTION * self.n

    def solve(self, s: NDArray[Any], rhs: NDArray[Any]) -> NDArray[np.complex128]:
        """``D(s)^-1 rhs`` at each s: rhs (k, n, c) or (n, c) (the same at every s);
        (k, n, c)."""
        columns = rhs.shape[-1]
        out = np.empty((s.size, self.n, columns), dtype=complex)
        if self.n == 0:
            return out
        if self.banded:
            self._solve_banded(s, rhs, out)
            return out
        step = max(1, DENSE_BLOCK // (self.n * self.n))
        for first in range(0, s.size, step):
            block = slice(first, first + step)
            D = self.dense(s[block])
            b = rhs[block] if rhs.ndim == 3 else np.broadcast_to(rhs, D.shape[:2] + (columns,))
            out[block] = np.linalg.solve(D, b)
        return out

    def _solve_banded(self, s, rhs, out) -> None:
        """`solve` by zgbsv on the renumbered dofs, one s at a time (entries made for a
        block of s at once)."""
        b = self.bandwidth
        position = np.empty(self.n, dtype=np.int64)
        position[self.order] = np.arange(self.n)
        i, j = position[self.rows], position[self.columns]
        # LAPACK's band storage with b extra rows for the fill-in of pivoting
        flat = (2 * b + i - j) * self.n + j
        height = 3 * b + 1
        step = max(1, DENSE_BLOCK // max(self.coefficients.shape[1], 1))
        inverse = self.order
        for first in range(0, s.size, step):
            values = self.entries(s[first : first + step])
            for k in range(values.shape[0]):
                band = np.zeros(height * self.n, dtype=complex)
                band[flat] = values[k]
                source = rhs[first + k] if rhs.ndim == 3 else rhs
                _, _, x, info = scipy.linalg.lapack.zgbsv(
                    b, b, band.reshape(height, self.n), source[inverse], overwrite_ab=1
                )
                if info > 0:
                    raise np.linalg.LinAlgError(f"D(s) is singular at s = {s[first + k]}")
                out[first + k, inverse] = x


def assembly(frame: Frame) -> Assembly:
    """The `Assembly` of `frame` (its free dofs as `Frame.dof` numbers them)."""
    layout = frame._require_dofs()
    n = int((layout >= 0).sum())
    elements: dict = {}  # element -> its functions' first column
    blocks = []  # (first column, patterns (F, m, m) global, dof indices)
    for member in frame._members:
        start = elements.setdefault(member.element, sum(_width(e) for e in elements))
        patterns = member.T.T @ member.element.patterns @ member.T
        blocks.append((start, patterns, frame._indices(layout, member.nodes)))
    for throw in frame._throw:
        start = elements.setdefault(throw.element, sum(_width(e) for e in elements))
        patterns = throw.T.T @ throw.element.patterns @ throw.T
        blocks.append((start, patterns, layout[throw.node]))
    width = sum(_width(e) for e in elements)
    dense = np.zeros((width + 3, n, n))
    for start, patterns, index in blocks:
        keep = np.flatnonzero(index >= 0)
        rows = index[keep]
        dense[start : start + patterns.shape[0], rows[:, None], rows[None, :]] += patterns[
            :, keep[:, None], keep[None, :]
        ]
    for column, kind in ((width, "mass"), (width + 1, "dashpot"), (width + 2, "spring")):
        for (node, d), value in frame._lumped[kind].items():
            index = layout[node, d]
            if index >= 0:
                dense[column, index, index] += value
    used = np.abs(dense).sum(axis=0) > 0
    used |= np.eye(n, dtype=bool)
    rows, columns = np.nonzero(used)
    order = np.arange(n)
    bandwidth = 0
    if n:
        graph = scipy.sparse.csr_matrix(used.astype(np.int8))
        order = np.asarray(
            scipy.sparse.csgraph.reverse_cuthill_mckee(graph, symmetric_mode=True), dtype=np.int64
        )
        position = np.empty(n, dtype=np.int64)
        position[order] = np.arange(n)
        bandwidth = int(np.abs(position[rows] - position[columns]).max())
    return Assembly(
        n=n,
        elements=tuple(elements),
        coefficients=dense[:, rows, columns],
        rows=rows.astype(np.int64),
        columns=columns.astype(np.int64),
        order=order,
        bandwidth=bandwidth,
    )


def _width(element) -> int:
    return int(element.patterns.shape[0])
