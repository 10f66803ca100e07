"""``specdyn record``: a record's intensity measures, and processing written back to a file.

Its options are defined here too (`add_record_parser`, which `specdyn.cli` calls): this
module only parses them into calls of `specdyn.records`, `specdyn.intensity` and
`specdyn.processing`.
"""

from __future__ import annotations

import argparse
from pathlib import Path


def add_record_parser(commands) -> None:
    """Add the ``record`` subcommand to the subparsers `commands`."""
    record = commands.add_parser(
        "record",
        help="a ground record's intensity measures; baseline, band-pass, resampling",
        description="Read RECORD (PEER .AT2 or CSV; units from its header: 'ag [g]', "
        "'acc [cm/s^2]', 't [ms]'), optionally process it (in this order: Butterworth "
        "band-pass with zero pads at both ends of 1.5 order / low corner each, kept as "
        "PEER does; baseline correction by a polynomial fitted to the displacement; "
        "resampling to a smaller step, exact for the reading), write the result to --out "
        "(.AT2 in g, or .csv in --length/s^2) and print its intensity measures with "
        "--measures (PGA, PGV, PGD exact between samples, Arias intensity, D5-75, D5-95, "
        "CAV, bracketed duration, mean period Tm; SI units).",
    )
    record.add_argument("record", type=Path, metavar="RECORD", help="CSV or .AT2 file")
    record.add_argument("--column", metavar="NAME", help="the CSV column (if several)")
    record.add_argument("--dt", type=float, metavar="S", help="step of a CSV of values only")
    record.add_argument(
        "--skip-rows", type=int, default=0, metavar="N", help="lines above a CSV's header"
    )
    record.add_argument(
        "--units", metavar="UNIT", help="unit of a CSV column whose header gives none (g, ...)"
    )
    record.add_argument(
        "--length", default="m", metavar="UNIT", help="length of a CSV output (m/s^2: m)"
    )
    record.add_argument(
        "--measures", action="store_true", help="print the intensity measures (a table)"
    )
    record.add_argument(
        "--measures-out", type=Path, metavar="FILE", help="write the measures as CSV too"
    )
    record.add_argument(
        "--interpolation",
        default="foh",
        choices=["foh", "zoh", "trig"],
        help="reading of the samples: foh (default), zoh (measures), trig (resampling)",
    )
    record.add_argument(
        "--bandpass",
        metavar="LO,HI",
        help="Butterworth corners in Hz: LO,HI (band-pass), LO, (high-pass) or ,HI (low-pass)",
    )
    record.add_argument("--order", type=int, default=4, metavar="N", help="filter order (4)")
    record.add_argument("--causal", action="store_true", help="one pass (default: acausal)")
    record.add_argument(
        "--cut-pads", action="store_true", help="cut the filter's zero pads off again"
    )
    record.add_argument(
        "--baseline", type=int, metavar="ORDER", help="polynomial order (2 to 10) for baseline"
    )
    record.add_argument("--resample", type=float, metavar="DT", help="a smaller step (s)")
    record.add_argument("--out", type=Path, metavar="FILE", help="processed record (.AT2/.csv)")
    record.add_argument("--quiet", action="store_true", help="print nothing but errors")
    record.set_defaults(run=run)


def _corners(text: str) -> tuple[float | None, float | None]:
    from specdyn._errors import UsageError

    parts = text.split(",")
    if len(parts) != 2 or not any(p.strip() for p in parts):
        raise UsageError(f"--bandpass {text!r}: expected LO,HI (Hz), LO, or ,HI")
    try:
        low, high = (float(p) if p.strip() else None for p in parts)
    except ValueError:
        raise UsageError(f"--bandpass {text!r}: not numbers") from None
    return low, high


def run(args: argparse.Namespace) -> int:
    """Run ``specdyn record``; return the exit code."""
    from specdyn import io, records
    from specdyn._errors import UsageError
    from specdyn.intensity import DESCRIPTIONS, intensity_measures
    from specdyn.processing import process

    processing = args.bandpass is not None or args.baseline is not None or args.resample is not None
    if not (processing or args.measures or args.measures_out):
        raise UsageError(
            "record: nothing to do: give --measures, or processing (--bandpass, --baseline, "
            "--resample) with --out"
        )
    if processing and args.out is None:
        raise UsageError("record: processing needs --out FILE (.AT2 or .csv)")
    if not processing and args.out is not None:
        raise UsageError("--out: no processing asked for (--bandpass, --baseline, --resample)")
    for path, suffixes in ((args.out, (".at2", ".csv")), (args.measures_out, (".csv",))):
        if path is not None and path.suffix.lower() not in suffixes:
            raise UsageError(f"{path}: the file name must end in {' or '.join(suffixes)}")
        if path is not None and path.resolve() == args.record.resolve():
            raise UsageError(f"{path}: is the input record; choose another output file")
    wants_measures = args.measures or args.measures_out is not None
    if wants_measures and args.interpolation == "trig":
        raise UsageError("--interpolation trig: the measures take foh or zoh")
    if args.interpolation == "zoh" and args.resample is not None:
        raise UsageError("--interpolation zoh: resampling is exact for foh or trig only")
    record = records.read_record(
        args.record,
        column=args.column,
        dt=args.dt,
        skip_rows=args.skip_rows,
        unit=args.units,
        length=args.length,
    )
    t, ag = record.t, record.ag
    steps: tuple[str, ...] = ()
    if processing:
        done = process(
            t,
            ag,
            bandpass_hz=None if args.bandpass is None else _corners(args.bandpass),
            order=args.order,
            causal=args.causal,
            keep_pads=not args.cut_pads,
            baseline=args.baseline,
            resample_dt=args.resample,
            interpolation="trig" if args.interpolation == "trig" else "foh",
        )
        t, ag, steps = done.t, done.ag, done.steps
    measures = None
    if wants_measures:
        reading = "zoh" if args.interpolation == "zoh" else "foh"
        measures = intensity_measures(t, ag, units=record.unit, interpolation=reading)
    writers = []
    note = "processed: " + "; ".join(steps) if steps else ""
    if args.out is not None:
        out = args.out
        if out.suffix.lower() == ".at2":

            def write(target: Path) -> None:
                records.write_at2(
                    target, t, ag, unit=record.unit, title=f"{args.record.name}", note=note
                )
        else:

            def write(target: Path) -> None:
                records.write_csv(target, t, ag, unit=record.unit, note=note)

        writers.append((out, write))
    if args.measures_out is not None and measures is not None:
        table = measures

        def write_measures(target: Path) -> None:
            import csv

            with open(target, "w", newline="") as handle:
                writer = csv.writer(handle)
                writer.writerow(["measure", "value", "unit", "description"])
                for name, value in table.items():
                    writer.writerow([name, repr(value), table.units[name], DESCRIPTIONS[name]])

        writers.append((args.measures_out, write_measures))
    io.write_all(writers)
    if not args.quiet:
        dt = (t[-1] - t[0]) / (t.size - 1)
        print(f"record: {args.record}, {t.size} samples, dt = {dt:.6g} s")
        print(f"units: {args.record}: {record.describe()}")
        if steps:
            print("processing: " + "; ".join(steps))
        if measures is not None and args.measures:
            which = "processed record" if steps else "record"
            print(f"intensity measures of the {which} ({measures.interpolation} reading):")
            print(measures.table())
        if writers:
            print("wrote " + ", ".join(str(path) for path, _ in writers))
    return 0
