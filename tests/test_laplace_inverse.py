"""Inverses of many small matrices at once (`specdyn.sam.laplace.inverse`) against
`numpy.linalg.inv`, general and symmetric (given by their upper triangles)."""

import numpy as np

from specdyn.sam.laplace.inverse import invert_batched, invert_symmetric


def test_invert_batched_against_numpy():
    rng = np.random.default_rng(2)
    for n in (1, 2, 3, 4):
        A = rng.standard_normal((n, n, 50)) + 1j * rng.standard_normal((n, n, 50))
        symmetric = A + A.transpose(1, 0, 2)
        rows, columns = np.triu_indices(n)  # the upper triangle, row by row
        for matrices, ours in (
            (A, invert_batched(A)),
            (symmetric, invert_symmetric(symmetric[rows, columns])),
        ):
            ref = np.linalg.inv(np.moveaxis(matrices, -1, 0))
            assert np.allclose(np.moveaxis(ours, -1, 0), ref, rtol=1e-12, atol=0.0)
