"""The alias bands' coarse grid (`specdyn.sam.laplace.bands`): its segment-by-segment
combination with the load's parts (`specdyn.sam.laplace.transforms._LoadParts`) against
the cubic through the four nearest grid points by `np.polyfit`, applied bin by bin."""

import numpy as np
import pytest

from specdyn.sam.laplace.bands import _AliasGrid
from specdyn.sam.laplace.transforms import _LoadParts


@pytest.mark.parametrize("batch", [1, 3])
@pytest.mark.parametrize("steady_jump", [False, True])
@pytest.mark.parametrize("stride, bins", [(1, 40), (4, 37), (8, 129), (128, 1000)])
def test_alias_grid_combine_against_entrywise_interpolation(stride, bins, steady_jump, batch):
    """The segment-by-segment combination equals the sums interpolated entry by entry (at
    each bin the cubic through the four nearest grid points, by np.polyfit) and applied bin
    by bin, with the jumps' part varying over the bins or the same at every bin (a jump at
    t0 only), for one case and several; the grid's interpolation reproduces a cubic."""
    rng = np.random.default_rng(stride)
    n = 2
    grid = _AliasGrid(stride, bins, period=2.0)
    size = grid.segments * stride
    sums = rng.standard_normal((5, n, n, grid.omega.size)) * (1 + 1j)
    sums += 1j * rng.standard_normal(sums.shape)
    loads = rng.standard_normal((2, batch, n, size + 5)) + 1j * rng.standard_normal(
        (2, batch, n, size + 5)
    )
    if steady_jump:
        loads[0] = loads[0, :, :, :1]
    velocity = rng.standard_normal((n, batch))
    parts = _LoadParts(batch, n)
    parts.add(1, loads[0, :, :, 0].T if steady_jump else loads[0])
    parts.add(0, loads[1])
    parts.add(2, velocity)
    ours = grid.joined(grid.combine(sums, parts))
    omega = 2 * np.pi * np.arange(size) / 2.0
    segment = np.arange(size) // stride  # grid points segment .. segment + 3 around each bin

    def at_bins(values):
        out = np.empty(size, dtype=complex)
        for k in np.unique(segment):
            x, y = grid.omega[k : k + 4], values[k : k + 4]
            here = segment == k
            out[here] = np.polyval(np.polyfit(x, y.real, 3), omega[here]) + 1j * np.polyval(
                np.polyfit(x, y.imag, 3), omega[here]
            )
        return out

    S = np.array([[[at_bins(sums[p, i, j]) for j in range(n)] for i in range(n)] for p in range(5)])
    for q in range(3):
        for b in range(batch):
            ref = (
                np.einsum("ijk,jk->ik", S[q + 1], loads[0, b, :, :size])
                + np.einsum("ijk,jk->ik", S[q], loads[1, b, :, :size])
                + np.einsum("ijk,j->ik", S[q + 2], velocity[:, b])
            )
            assert np.allclose(ours[q, b], ref, rtol=1e-9, atol=1e-9)
    # a part of the segments, and r, r' only: the same as the whole
    whole = grid.combine(sums, parts)
    part = slice(grid.segments // 3, grid.segments - grid.segments // 4)
    assert np.allclose(grid.combine(sums, parts, segments=part), whole[..., part, :])
    assert np.allclose(grid.combine(sums, parts, orders=2), whole[:2])
    assert np.allclose(grid.combined(sums, parts, orders=3, run=3), ours)
    cubic = 1.0 + grid.omega * (0.5 - 0.1j) - 0.2 * grid.omega**3
    assert np.allclose(grid.interpolate(cubic), 1.0 + omega * (0.5 - 0.1j) - 0.2 * omega**3)


@pytest.mark.parametrize("x", [0.5, (3.0 - 5.0**0.5) / 2.0, 0.1, 0.9])
def test_alias_grid_at_a_fraction_reproduces_a_cubic(x):
    """`_AliasGrid.at` interpolates to a fraction of each segment: exact for a cubic in w
    (what four-point Lagrange interpolation must be), and the middle's formula at x = 1/2."""
    grid = _AliasGrid(8, 100, period=3.0)
    coefficients = np.array([0.3 - 1j, -2.0, 0.5j, 1.5])

    def cubic(w):
        return np.polyval(coefficients, w / 10.0)

    assert np.allclose(grid.at(cubic(grid.omega), x), cubic(grid.inside(x)), rtol=1e-12)
    values = np.random.default_rng(1).standard_normal(grid.omega.size)
    assert np.allclose(grid.at(values, 0.5), grid.at_middle(values), rtol=0, atol=1e-15)


def test_a_ripple_in_phase_with_the_middles_is_seen_at_the_other_fraction():
    """A ripple of G whose period divides half a segment is the same at every grid point and
    middle (cubic interpolation looks exact there) but not at the golden-section point of
    CHECK_FRACTIONS, where the interpolation misses it by its full size."""
    from specdyn.sam.laplace.bands import CHECK_FRACTIONS

    grid = _AliasGrid(8, 200, period=2.0)
    step = grid.omega[1] - grid.omega[0]  # 8 bins

    def ripple(w):
        return 1.0 + 1e-4 * np.cos(2 * np.pi * w / (step / 4))  # period: 2 bins

    middle, other = CHECK_FRACTIONS
    assert np.abs(grid.at(ripple(grid.omega), middle) - ripple(grid.inside(middle))).max() < 1e-12
    missed = np.abs(grid.at(ripple(grid.omega), other) - ripple(grid.inside(other))).max()
    assert missed > 1e-5
