"""``specdyn rsa``: response-spectrum analysis of a model file's system under a design or
tabulated spectrum (`specdyn.response_spectrum_analysis`)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from specdyn._errors import UsageError, raised_by_specdyn
from specdyn.commands._common import default_output, number_list

#: The library's argument names in the words of `specdyn rsa`.
RSA_OPTIONS = {
    "`combination`": "--combination",
    "`n_modes`": "--modes",
    "`direction`": "--direction",
    "`storey_heights`": "--storey-heights",
    "`spectrum`": "--spectrum",
}


def run(args: argparse.Namespace) -> int:
    """Run ``specdyn rsa``; return the exit code."""
    import warnings

    from specdyn import io
    from specdyn.design_spectra import spectrum_from_text
    from specdyn.rsa import response_spectrum_analysis

    system, length, model_direction, model_heights = io.read_structure(args.model)
    try:
        spectrum = spectrum_from_text(args.spectrum)
    except ValueError as exc:
        raise UsageError(f"--spectrum: {exc}") from None
    output = default_output(args.out, "rsa.csv", "rsa", args.force)
    if output.suffix.lower() != ".csv":
        raise UsageError(f"{output}: the file name must end in .csv")
    if output.resolve() in (args.model.resolve(), Path(args.spectrum).resolve()):
        raise UsageError(f"{output}: is an input; choose another output file")
    direction = (
        model_direction if args.direction is None else number_list(args.direction, "--direction")
    )
    heights: float | list[float] | None = (
        None if model_heights is None else [float(h) for h in model_heights]
    )
    if args.storey_heights is not None:
        given = number_list(args.storey_heights, "--storey-heights")
        heights = given[0] if len(given) == 1 else given
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", UserWarning)
        try:
            result = response_spectrum_analysis(
                system,
                spectrum,
                direction,
                combination=args.combination,
                n_modes=args.modes,
                missing_mass=not args.no_missing_mass,
                storey_heights=heights,
                length=length,
            )
        except ValueError as exc:
            if not raised_by_specdyn(exc):
                raise
            message = str(exc)
            for name, option in RSA_OPTIONS.items():
                message = message.replace(name, option)
            raise UsageError(f"{args.model}: {message}") from None
    for warning in caught:
        print(f"specdyn: warning: {warning.message}", file=sys.stderr)
    io.write_all([(output, result.to_csv)])
    if not args.quiet:
        share = 100 * float(result.participation.sum())
        print(
            f"rsa: {result.periods.size} modes ({share:.1f} % of the mass), "
            f"{'random-vibration equivalence (memory terms), ' if not result.modal else ''}"
            f"{result.combination}, base shear {float(result.combined['base_shear']):.6g} "
            f"-> {output}"
        )
    return 0
