"""The complex-frequency SAM's error estimate: the second evaluation's settings and the
estimate from its difference to the first (see `specdyn.sam.window`)."""

from __future__ import annotations

import numpy as np

#: The second evaluation (the error estimate): the same period, sigma times CHECK_SIGMA (a
#: larger wrap-around, a smaller round-off), the alias grid's stride divided by
#: CHECK_STRIDE_DIVISOR (its interpolation error far below the first's) and more bands.
CHECK_SIGMA = 0.95
CHECK_STRIDE_DIVISOR = 2
#: The check sums at least this many more pairs of alias bands (`_extra`); the estimate is
#: CHECK_SAFETY times the extrapolated difference plus the round-off (measured against the
#: exact rational path on 1200 random systems whose general terms are two Maxwell branches
#: each: u's and v's estimates never below the true error and at most 8.3 times the larger
#: of it and the round-off part, median 2.3; on 500 with a dashpot and three branches in
#: one g, time steps 0.003-0.06 s and 16-2000 samples: never below, above 10 times in 2, at
#: most 15).
CHECK_EXTRA_BANDS = 2


def _extra(bands):
    """The pairs of bands that the check sums beyond the first evaluation's: as many again
    (at least CHECK_EXTRA_BANDS), so that its own band error is far below the first's."""
    return max(CHECK_EXTRA_BANDS, bands)


CHECK_SAFETY = 2.2
#: The estimate's round-off part: ROUNDOFF_GROWTH eps |u| grown by exp(sigma t) to the end,
#: plus ROUNDOFF_FLOOR |u| (the remainder's own round-off and that of many alias bands: up
#: to 1.5e-10 of u was seen on records of 16 samples that the rest of the estimate missed).
ROUNDOFF_GROWTH = 2.0
ROUNDOFF_FLOOR = 1e-10
#: A RuntimeWarning when u's estimate is more than this fraction of u's size.
WARN_RTOL = 1e-6


def _decay(sizes):
    """p of the pairs' sizes falling off as m^-p, from the last two pairs (inf if unknown)."""
    count = len(sizes) - 1
    if count < 2:
        return np.full(3, np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        p = np.log(sizes[-2] / sizes[-1]) / np.log(count / (count - 1))
    return np.where(np.isfinite(p), p, np.inf)


#: When the first evaluation stopped at its most pairs without converging, the pairs left
#: out are taken to fall off no faster than m^-SLOW_DECAY: a response with kinks (a rod's
#: echoes) has pairs falling as m^-2 whose last two swing by a few times from one to the
#: next; their fall-off measured from those two overstated it, and an undamped rod's
#: estimate came out at 0.91 times its error (now about half of that).
SLOW_DECAY = 2.0


def error_estimate(*, first, check, decay, bands, growth, scale, converged=True):
    """u's, v's and a's error estimates (3,) from the first evaluation's remainder `first`
    and the check's `check` (each (3, batch, n_out_dofs, n_t)), the exponents `decay` of the
    first's pairs' fall-off (`_decay`), its number of pairs `bands` and whether they
    `converged` (else the fall-off is at most SLOW_DECAY), the window's round-off growth
    exp(sigma t_end) `growth` and the sizes `scale` of u, v, a (see the module
    `specdyn.sam.window`)."""
    sigma_error = np.abs(first - check).max(axis=(1, 2, 3), initial=0.0)
    # The check's wrap-around is larger (exp(-CHECK_SIGMA sigma T), about three times the
    # first's), its alias grid finer and it sums `_extra` more pairs of bands: the
    # difference is at least the first one's window error, plus its interpolation error and
    # the bands between; the bands beyond fall off as
    # m^-p (p from the last pairs), so the whole tail is the difference over
    # 1 - (B / (B + extra))^(p - 1) (Richardson's extrapolation)
    exponent = np.clip(decay - 1.0, 0.5, 8.0 if converged else SLOW_DECAY - 1.0)
    part = (bands / (bands + _extra(bands))) ** exponent if bands else np.zeros(3)
    # plus the round-off of the window itself: eps |u| grown by exp(sigma t) to the end
    roundoff = (ROUNDOFF_GROWTH * np.finfo(float).eps * growth + ROUNDOFF_FLOOR) * scale
    return CHECK_SAFETY * sigma_error / (1.0 - part) + roundoff
