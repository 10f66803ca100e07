"""``specdyn random``: the stationary response of a model file's system to a random ground
motion or force of a given PSD (`specdyn.random_response`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from specdyn._errors import UsageError
from specdyn.commands._common import default_output, number_list


def run(args: argparse.Namespace) -> int:
    """Run ``specdyn random``; return the exit code."""
    import numpy as np

    from specdyn import io
    from specdyn.psd import psd_from_text
    from specdyn.random_vibration import random_response
    from specdyn.units import LENGTH_UNITS

    system, length, model_direction, model_heights = io.read_structure(args.model)
    try:
        psd = psd_from_text(args.psd, args.units)
    except ValueError as exc:  # the description's own errors, in the command line's words
        if not str(exc).startswith(f"psd {args.psd!r}: "):
            raise
        raise UsageError(f"--{exc}") from None
    where: dict = {}
    for option, key in (
        ("--direction", "direction"),
        ("--load", "load"),
        ("--storey-heights", "storey_heights"),
    ):
        text = getattr(args, key)
        if text is not None:
            where[key] = number_list(text, option)
    # the model file's [load] direction and [system] storey_heights unless given here
    if "direction" not in where and "load" not in where and model_direction is not None:
        where["direction"] = model_direction
    if "storey_heights" not in where and model_heights is not None:
        where["storey_heights"] = model_heights
    # a ground motion's PSD is in SI ((m/s^2)^2/Hz or g^2/Hz): in a model of another length
    # unit, every response (linear in the input) is 1 / (metres per unit) as large
    scale = 1.0 if "load" in where else 1.0 / LENGTH_UNITS[length]
    if not (np.isfinite(args.duration) and args.duration > 0):
        raise UsageError(f"--duration: must be a positive number of seconds; got {args.duration}")
    output = default_output(args.out, "rms.csv", "random", args.force)
    if output.suffix.lower() != ".csv":
        raise UsageError(f"{output}: the file name must end in .csv")
    rr = random_response(system, psd, **where)
    rows = []
    for name, rms in rr.rms.items():
        rms = scale * np.atleast_1d(rms)
        with np.errstate(invalid="ignore"):
            finite = np.isfinite(rms) & (rms > 0)
        factor = np.full(rms.shape, np.nan)
        if finite.any():
            peak = rr.peak_factor(name, args.duration, args.peak_method)
            factor = np.where(finite, np.atleast_1d(peak), np.nan)
        rate, delta = np.atleast_1d(rr.crossing_rate[name]), np.atleast_1d(rr.bandwidth[name])
        for i in range(rms.size):
            dof = "" if rms.size == 1 and name == "base_shear" else str(i + 1)
            numbers = (rms[i], rate[i], delta[i], factor[i], factor[i] * rms[i])
            rows.append(",".join([name, dof, *(f"{x:.12g}" for x in numbers)]))

    def write_csv(target: Path) -> None:
        header = "quantity,dof,rms,crossing_rate [Hz],bandwidth,peak_factor,expected_peak"
        target.write_text("\n".join([header, *rows]) + "\n")

    io.write_all([(output, write_csv)])
    if not args.quiet:
        print(
            f"random: {rr.method}, base shear rms {scale * float(rr.rms['base_shear']):.6g}, "
            f"{args.peak_method} peaks over {args.duration:g} s -> {output}"
        )
        if "load" not in where:
            print(f"units: lengths in {length} (the model's [units] length), the PSD in SI")
    return 0
