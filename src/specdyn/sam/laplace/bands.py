"""The alias bands' coarse grid of bins, its cubic interpolation and the bands it is
checked on (see `specdyn.sam.window`)."""

from __future__ import annotations

import numpy as np

from specdyn._blas import matmul_new

#: Alias bands: G exact on every INTERPOLATION_STRIDE-th bin (at most), cubic between, if
#: that matches G to INTERPOLATION_RTOL of its size at CHECK_FRACTIONS of every segment:
#: its middle, and a point that no ripple of G commensurate with the middle can hide from
#: (a golden-section fraction: an undamped rod's G ripples with period pi c / L in w, which
#: on a rod of 2 L / c close to half the period falls on every middle in the same phase:
#: cubic then missed 7e-5 of the peak that the middles did not show).
INTERPOLATION_STRIDE = 128
INTERPOLATION_RTOL = 1e-8
CHECK_FRACTIONS = (0.5, (3.0 - 5.0**0.5) / 2.0)


def _resonant_bands(resonances, omega_s, max_bands):
    """The alias bands m on which the alias grid is checked: +1 and -1, and every band
    (m w_s + w_n, 0 <= w_n <= w_s / 2) that comes within w_s / 4 of one of `resonances`
    (as +w or -w, where G peaks), up to `max_bands` pairs."""
    half = 0.5 * omega_s  # a band's width
    bands = np.array([m for k in range(1, max_bands + 1) for m in (k, -k)])
    low = bands[:, None] * omega_s
    peaks = np.concatenate([np.abs(resonances), -np.abs(resonances)])[None, :]
    near = ((low - 0.5 * half <= peaks) & (peaks <= low + 1.5 * half)).any(axis=1)
    found = {1, -1} | {int(m) for m in bands[near]}
    return sorted(found, key=lambda m: (abs(m), -m))


class _AliasGrid:
    """Every `stride`-th bin, from one before bin 0 to two past the last of `bins`, on
    which the alias bands' G is evaluated, and cubic (four-point Lagrange) interpolation
    between them, segment by segment: bin ``k stride + j`` lies in segment k (between grid
    points k and k + 1, which are `omega[k + 1]` and `omega[k + 2]`) at the fraction
    ``x = j / stride``, and takes the grid's values at k - 1 .. k + 2 with `weights`."""

    def __init__(self, stride: int, bins: int, period: float) -> None:
        self.stride = stride
        self.segments = -(-bins // stride)
        self.omega = 2 * np.pi * stride * np.arange(-1, self.segments + 2) / period
        x = np.arange(stride) / stride
        self.weights = np.array(
            [
                -x * (x - 1) * (x - 2) / 6,
                (x + 1) * (x - 1) * (x - 2) / 2,
                -(x + 1) * x * (x - 2) / 2,
                (x + 1) * x * (x - 1) / 6,
            ]
        )
        #: the weights for interleaved (re, im) pairs: row 2 p + r takes part r of point p
        #: into part r of each bin
        self.pair_weights = np.zeros((8, 2 * stride))
        for point in range(4):
            for part in range(2):
                self.pair_weights[2 * point + part, part::2] = self.weights[point]

    def inside(self, x: float):
        """The frequencies at the fraction `x` (0 < x < 1) of each segment."""
        return self.omega[1:-2] + x * (self.omega[1] - self.omega[0])

    def at_middle(self, values):
        """values (..., grid) interpolated halfway through each segment (..., segments)."""
        end = self.segments
        inner = values[..., 1 : end + 1] + values[..., 2 : end + 2]
        outer = values[..., 0:end] + values[..., 3 : end + 3]
        return (9.0 * inner - outer) / 16.0

    def at(self, values, x: float):
        """values (..., grid) interpolated to the fraction `x` of each segment (..., segments):
        the four-point Lagrange weights of the bins, at x."""
        if x == 0.5:
            return self.at_middle(values)
        end = self.segments
        weights = (
            -x * (x - 1) * (x - 2) / 6,
            (x + 1) * (x - 1) * (x - 2) / 2,
            -(x + 1) * x * (x - 2) / 2,
            (x + 1) * x * (x - 1) / 6,
        )
        return sum(w * values[..., k : k + end] for k, w in enumerate(weights))

    def joined(self, values):
        """values (..., segments, stride) as (..., segments * stride)."""
        return values.reshape(values.shape[:-2] + (-1,))

    def interpolate(self, values, segments=None):
        """values (..., grid) interpolated to every bin of the `segments` (a slice; all by
        default): (..., segments * stride)."""
        first, stop, _ = (segments or slice(0, self.segments)).indices(self.segments)
        near = values[..., first : stop + 3]
        return self.joined(self._interpolated(near, self.weights, stop - first))

    @staticmethod
    def steady_products(sums, parts, orders=3):
        """The steady parts' products with the sums at every grid point,
        sum_j S_(q+o)[i, j] X_o[j, b]: (orders, n, batch, grid), or None without steady
        parts (for `combine`, made once for all its segments)."""
        if not parts.steady:
            return None
        out = np.zeros((orders, parts.n, parts.batch, sums.shape[-1]), dtype=complex)
        for o, x in parts.steady:
            for j in range(parts.n):
                out += sums[o : o + orders, :, j, None, :] * x[j, :, None]
        return out

    def combine(self, sums, parts, orders=3, segments=None, steady=None):
        """sum_m s_m^q G(s_m) B(s_m) for q < `orders` (of r, r', r''), from the sums S_p
        (5, n, n, grid) at the grid and the load's parts (`_LoadParts`): sum over the parts
        of S_(q+o) X_o, on the `segments` (a slice; all by default), segment by segment:
        one product of the four grid points' sums side by side with the segment's load
        times each point's weight, stacked. The steady parts' products with the sums at the
        grid points are columns of that product too (their loads: the weights), for one
        case; for several, they are interpolated by a product of their own (`steady`: those
        products at every grid point, `steady_products`, made here if not given). A view
        (orders, batch, n, segments, stride)."""
        batch, n, stride = parts.batch, parts.n, self.stride
        first, stop, _ = (segments or slice(0, self.segments)).indices(self.segments)
        end = stop - first
        near = sums[..., first : stop + 3]
        # at each grid point, rows (q, i) and columns (part, j): [S_(q+o) for each part]
        blocks = [near[o : o + orders] for o, _ in parts.varying]
        if steady is None:
            steady = self.steady_products(near, parts, orders)
        else:
            steady = steady[..., first : stop + 3]
        if steady is not None and batch == 1:
            blocks.append(steady)
        k = len(parts.varying)
        width = sum(block.shape[2] for block in blocks)
        shape = (end, orders, n, batch, stride)
        out = None
        if width:
            matrices = np.concatenate(blocks, axis=2).reshape(orders * n, width, -1)
            matrices = matrices.transpose(2, 0, 1)  # (grid, qn, width)
            side = np.concatenate([matrices[point : point + end] for point in range(4)], axis=2)
            # the segment's load (segments, (part, j), (batch, bin)) times each weight
            weighted = np.empty((end, 4, width, batch, stride), dtype=complex)
            if k:
                columns = np.stack(
                    [x[..., first * stride : stop * stride] for _, x in parts.varying]
                )
                columns = columns.reshape(k, batch, n, end, stride)
                columns = columns.transpose(3, 0, 2, 1, 4).reshape(end, 1, k * n, batch, stride)
                np.multiply(columns, self.weights[:, None, None], out=weighted[:, :, : k * n])
            if width > k * n:  # the steady parts' column: the weights themselves
                weighted[:, :, k * n :] = self.weights[:, None, None]
            out = (side @ weighted.reshape(end, 4 * width, batch * stride)).reshape(shape)
        if out is None:
            out = np.zeros(shape, dtype=complex)
        if steady is not None and batch > 1:
            # the steady parts at the grid points (grid, (q, i, batch)), interpolated
            steady = steady.transpose(3, 0, 1, 2).reshape(end + 3, -1)
            windows = np.stack([steady[point : point + end] for point in range(4)], axis=-1)
            pairs = windows.reshape(-1, 4).view(float)  # (re, im) of the four points, in turn
            out += matmul_new(pairs, self.pair_weights, float).view(complex).reshape(out.shape)
        return out.transpose(1, 3, 2, 0, 4)

    def combined(self, sums, parts, orders, run):
        """`combine` on every segment, `run` segments at a time (their temporaries stay in
        the cache): (orders, batch, n, segments * stride)."""
        shape = (orders, parts.batch, parts.n, self.segments * self.stride)
        out = np.empty(shape, dtype=complex)
        steady = self.steady_products(sums, parts, orders)
        for first in range(0, self.segments, run):
            stop = min(first + run, self.segments)
            part = self.combine(sums, parts, orders, segments=slice(first, stop), steady=steady)
            out[..., first * self.stride : stop * self.stride].reshape(part.shape)[...] = part
        return out

    @staticmethod
    def _interpolated(values, weights, end):
        """values (..., end + 3) at grid points interpolated with `weights` (4, stride) over
        `end` segments: (..., end, stride)."""
        full = values[..., 0:end, None] * weights[0]
        for point in range(1, 4):
            full += values[..., point : point + end, None] * weights[point]
        return full


def _padded_bins(bins):
    """The length of a spectrum of `bins` bins with zero bins after its last up to a multiple
    of INTERPOLATION_STRIDE (so a whole number of any alias grid's segments)."""
    return -(-bins // INTERPOLATION_STRIDE) * INTERPOLATION_STRIDE
