"""``specdyn batch``: one model, many records, a table of their peaks (`specdyn.batch`, on
dask)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from specdyn._errors import UsageError
from specdyn.commands._common import default_output, peaks_at_samples


def run(args: argparse.Namespace) -> int:
    """Run ``specdyn batch``; return the exit code (2 if a record failed)."""
    import numpy as np

    from specdyn import batch, io
    from specdyn.solve import method_options

    try:
        import dask  # noqa: F401
    except ImportError:
        raise UsageError('specdyn batch needs dask: pip install "specdyn[dask]"') from None
    model = io.read_model(args.model)
    from specdyn.frame import Frame

    if isinstance(model.system, Frame):
        raise UsageError(
            f"{args.model}: specdyn batch takes a [system]; solve a [frame] one record at a "
            "time with specdyn solve"
        )
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers: need at least 1; got {args.workers}")
    output = default_output(args.out, "peaks.csv", "batch", args.force)
    if output.suffix.lower() != ".csv":
        raise UsageError(f"{output}: the file name must end in .csv")
    if output.resolve() in {Path(r).resolve() for r in args.records} | set(model.inputs):
        raise UsageError(f"{output}: is an input; choose another output file")
    options = {k: v for k, v in model.options.items() if k in method_options(model.method)}
    histories = None
    if args.histories is not None:
        try:
            import zarr  # noqa: F401
        except ImportError:
            raise UsageError('--histories needs zarr: pip install "specdyn[dask]"') from None
        batch.start_histories(args.histories, args.records)
        histories = str(args.histories.resolve())
    from specdyn.response_peaks import unavailable

    reason = None if args.samples_only_peaks else unavailable(model.system, model.method, True)
    samples_only = args.samples_only_peaks or peaks_at_samples(model, reason)
    rows, errors = batch.run(
        model,
        [str(r) for r in args.records],
        method=model.method,
        options=options,
        scheduler=args.scheduler,
        workers=args.workers,
        progress=not args.quiet,
        histories=histories,
        samples_only=samples_only,
    )
    header = ",".join(batch.columns(model))

    def write_csv(target: Path) -> None:
        with open(target, "w", newline="") as handle:
            handle.write(header + "\n")
            for name, peaks in rows:  # the record as given (quoted if it holds a comma)
                quoted = '"' + name.replace('"', '""') + '"'
                label = quoted if "," in name or '"' in name else name
                handle.write(label + "," + ",".join(f"{x:.17g}" for x in np.asarray(peaks)) + "\n")

    if rows:
        io.write_all([(output, write_csv)])
    for name, message in errors:  # the record named once, as given
        resolved = str(Path(name).resolve())
        if message.startswith(resolved + " ("):  # a record that cannot be read
            print(f"specdyn: error: {name}{message[len(resolved) :]}", file=sys.stderr)
        else:  # one that cannot be solved
            print(f"specdyn: error: {name}: {message}", file=sys.stderr)
    if not args.quiet and rows:
        print(f"batch: {len(rows)} of {len(args.records)} records -> {output}")
    return 2 if errors else 0
