"""The options of every method, declared once: names, defaults and checks.

The solvers (`specdyn.sam`, `specdyn.modal`, ...) take their options from here, and so do
readers that must check a method's options before anything is solved (the model file's
``[analysis]`` table), without importing any solver.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

import numpy as np

from specdyn import _validation as check
from specdyn.loads import HOLDS
from specdyn.options import Option, interpolation_option

#: The readings of sampled loads that the SAM takes (the holds and the paper's trig).
SAM_INTERPOLATIONS = ("trig", "zoh", "foh", "exact")
#: More RK4 substeps than this per sample is a mistake (the method is not exact anyway).
MAX_SUBSTEPS = 10_000
#: The integrators that `ivp_method` may name.
IVP_METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")


def _fft_workers(value):
    return None if value is None else check.whole_number(value, "fft_workers", low=1)


def _pad(value):
    return check.whole_number(value, "pad", low=0)


SAM = (
    interpolation_option(SAM_INTERPOLATIONS, None),
    Option("pad", 0, _pad),
    Option("jump_average", False, lambda value: check.flag(value, "jump_average")),
    Option("fft_workers", None, _fft_workers, former_names=("workers",)),
)
MODAL = (interpolation_option(HOLDS, None),)
STATESPACE = (interpolation_option(HOLDS, None),)
RK4 = (
    Option("substeps", 1, lambda v: check.whole_number(v, "substeps", low=1, high=MAX_SUBSTEPS)),
)
# solve_ivp's own limits: rtol at least 100 eps, atol non-negative
RK45 = (
    Option(
        "rtol", 1e-8, lambda v: check.number(v, "rtol", low=100 * np.finfo(float).eps, high=1.0)
    ),
    Option("atol", 1e-12, lambda v: check.number(v, "atol", low=0.0)),
    Option("ivp_method", "RK45", lambda v: check.check_choice(v, "ivp_method", IVP_METHODS)),
)
NEWMARK = (
    Option("beta", 0.25, lambda v: check.number(v, "beta", low=0.0, low_open=True)),
    Option("gamma", 0.5, lambda v: check.number(v, "gamma", low=0.0)),
    Option("allow_unstable", False, lambda v: check.flag(v, "allow_unstable")),
)

#: Method name -> its options, in the order `specdyn.METHODS` lists the methods (read-only).
OPTIONS_BY_METHOD: Mapping[str, tuple[Option, ...]] = MappingProxyType(
    {
        "sam": SAM,
        "modal": MODAL,
        "rk4": RK4,
        "rk45": RK45,
        "statespace": STATESPACE,
        "newmark": NEWMARK,
    }
)
