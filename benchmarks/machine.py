"""The machine line every benchmark prints first: processor, cores, system, and the versions
that its timings depend on."""

from __future__ import annotations

import os
import platform

import numpy as np
import scipy


def machine_line(*extras: str) -> str:
    """``machine: CPU, cores, system; Python, numpy, scipy[, extras]; OPENBLAS_CORETYPE``."""
    cpu = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo") as handle:
            cpu = next(line.split(":", 1)[1].strip() for line in handle if "model name" in line)
    except (OSError, StopIteration):
        pass
    versions = [
        f"Python {platform.python_version()}",
        f"numpy {np.__version__}",
        f"scipy {scipy.__version__}",
        *extras,
    ]
    return (
        f"machine: {cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}; "
        f"{', '.join(versions)}; "
        f"OPENBLAS_CORETYPE={os.environ.get('OPENBLAS_CORETYPE', 'unset')}"
    )
