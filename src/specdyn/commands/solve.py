"""``specdyn solve``: a model file's response, written as CSV or NPZ, a plot and a table of
peaks."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from specdyn._errors import UsageError, raised_by_specdyn
from specdyn.commands._common import Progress, peaks_at_samples


def run(args: argparse.Namespace) -> int:
    """Run ``specdyn solve``; return the exit code."""
    from specdyn import io
    from specdyn._errors import InputError
    from specdyn.frame import Frame
    from specdyn.io.frame_table import FRAME_METHOD
    from specdyn.io.model_checks import SUPPORT_METHODS
    from specdyn.loads import PiecewiseLinear
    from specdyn.outputs import model_peak_rows
    from specdyn.solve import method_options, solve

    progress = Progress(args.quiet)
    progress(f"reading {args.model}")
    model = io.read_model(args.model)
    method = args.method or model.method
    if isinstance(model.system, Frame) and method != FRAME_METHOD:
        raise UsageError(
            f"--method {method}: a [frame] is solved by method {FRAME_METHOD!r} only (its "
            "members' exact stiffness depends on the frequency)"
        )
    if model.supports is not None and method not in SUPPORT_METHODS:
        raise UsageError(
            f"--method {method}: [[load.support]] motions are solved by "
            + ", ".join(map(repr, SUPPORT_METHODS))
            + " only"
        )
    if args.interpolation == "exact" and not isinstance(model.force, PiecewiseLinear):
        raise UsageError(
            "--interpolation exact: is for a [load] piecewise; this load has samples only "
            "(foh: straight lines between them, zoh: held values)"
        )
    # options of the model's method that the chosen one also takes
    options = {k: v for k, v in model.options.items() if k in method_options(method)}
    if args.interpolation is not None:
        if "interpolation" not in method_options(method):
            raise UsageError(f"--interpolation: method {method!r} does not take an interpolation")
        options["interpolation"] = args.interpolation
    output = args.out or model.output
    plot = None if args.no_plot else (args.plot or model.plot)
    summary = model.summary
    for target in (output, plot, summary):
        if target is not None and target.resolve() in model.inputs:
            raise UsageError(f"{target}: is an input of {args.model}; choose another output file")
    if (args.out is not None or args.plot is not None) and not args.force:
        # a run that names its outputs overwrites only those (or, with --force, the rest)
        from_model = (
            ("file", None if args.out is not None else output),
            ("plot", None if args.plot is not None else plot),
            ("summary", summary),
        )
        for key, path in from_model:
            if path is not None and path.exists():
                hint = " (or --no-plot)" if key == "plot" else ""
                raise UsageError(
                    f"{path}: [output] {key} of {args.model} exists and this run names its own "
                    f"outputs (--out/--plot); give --force to overwrite it too{hint}"
                )
    if output is None and plot is None and summary is None:
        raise UsageError(
            f"{args.model}: no output: give [output] file, plot or summary, or --out/--plot"
        )
    for path, suffixes in ((output, (".csv", ".npz")), (plot, (".png", ".pdf", ".svg"))):
        if path is not None and path.suffix.lower() not in suffixes:
            raise UsageError(f"{path}: the file name must end in {' or '.join(suffixes)}")
    warn_about_the_step(model)
    progress(f"solving {model.system.n_dof} dof, {model.t.size} samples by {method}")
    try:
        if model.supports is not None:
            return _run_supports(args, model, method, options, output, plot, summary, progress)
        response = solve(
            model.system, model.t, model.force, model.u0, model.v0, method=method, **options
        )
    except (ValueError, TypeError) as exc:
        if not raised_by_specdyn(exc):
            raise  # not the model's fault: an internal error
        message = in_file_words(
            str(exc).splitlines()[0], method_options(method), args.interpolation
        )
        raise UsageError(f"{args.model}: {message}") from exc
    dofs = model.dofs if model.dofs is not None else list(range(model.system.n_dof))
    writers = []
    extra = None
    if model.ground is not None and response.u.shape[0] == model.system.n_dof:
        from specdyn.outputs import ground_motion_outputs, storey_columns

        # a ground motion: absolute accelerations beside the relative response
        extra = {"a_abs": ground_motion_outputs(model.system, response, *model.ground)["a_abs"]}
        if model.storey_heights is not None:  # and the storeys' drifts, shears, moments
            extra |= storey_columns(model.system, response, model.storey_heights, model.ground)
    if output is not None:
        labels = model.dof_labels  # a frame's dofs by name, a system's by number
        writers.append(
            (output, lambda target: io.write_response(target, response, dofs, extra, labels))
        )
    if plot is not None:
        writers.append(
            (
                plot,
                lambda target: write_plot(
                    target, response, dofs, model.units, model.base_excitation, plot.suffix[1:]
                ),
            )
        )
    if summary is not None:
        samples_only = args.samples_only_peaks or peaks_at_samples(model, response.between)
        try:
            rows = model_peak_rows(model, response, samples_only=samples_only)
        except InputError:  # the model asks for rows that need every dof
            raise
        except ValueError as exc:  # no exact peaks between samples for this response
            raise UsageError(f"{args.model}: {exc} (or --samples-only-peaks)") from None
        writers.append((summary, lambda target: io.write_peaks(target, rows, model.dof_labels)))
    progress("writing " + ", ".join(str(path) for path, _ in writers))
    io.write_all(writers)
    if not args.quiet:
        written = ", ".join(str(path) for path, _ in writers)
        for note in model.notes:  # the units read and converted, one line
            print(note)
        reading = response.info.get("interpolation")
        how = f"{method} ({reading} reading of the load)" if reading else method
        print(f"{how}: {model.system.n_dof} dof, {model.t.size} samples -> {written}")
    return 0


def _run_supports(args, model, method, options, output, plot, summary, progress) -> int:
    """`specdyn solve` of a model with [[load.support]]: the free dofs' response."""
    from specdyn import io
    from specdyn.outputs import support_peak_rows, write_support_response
    from specdyn.solve import solve

    free = [d for d in range(model.system.n_dof) if d not in model.supports]
    response = solve(
        model.system,
        model.t,
        None,
        model.u0[free],
        model.v0[free],
        method=method,
        supports=model.supports,
        **options,
    )
    writers = []
    if output is not None:
        writers.append((output, lambda target: write_support_response(target, response)))
    if plot is not None:
        shown = list(range(len(free)))
        writers.append(
            (
                plot,
                lambda target: write_plot(
                    target, response, shown, model.units, True, plot.suffix[1:]
                ),
            )
        )
    if summary is not None:
        try:
            rows = support_peak_rows(response, samples_only=args.samples_only_peaks)
        except ValueError as exc:
            raise UsageError(f"{args.model}: {exc} (or --samples-only-peaks)") from None
        writers.append((summary, lambda target: io.write_peaks(target, rows)))
    progress("writing " + ", ".join(str(path) for path, _ in writers))
    io.write_all(writers)
    if not args.quiet:
        written = ", ".join(str(path) for path, _ in writers)
        print(
            f"{method}: {len(free)} free dof, {len(model.supports)} supports, "
            f"{model.t.size} samples -> {written}"
        )
    return 0


def in_file_words(message: str, names, interpolation: str | None) -> str:
    """A solver's message with the method's option `names` (`pad`) as the model file's keys
    ([analysis] pad) or, for an interpolation given on the command line, --interpolation."""
    for key in names:
        said = (
            "--interpolation" if key == "interpolation" and interpolation else f"[analysis] {key}"
        )
        message = message.replace(f"`{key}`", said)
    return message


def warn_about_the_step(model) -> None:
    """A warning on stderr when the record's step is longer than every natural period (a
    time column in milliseconds read as seconds, say): the answer is then rarely meant."""
    import numpy as np

    from specdyn._validation import long_step
    from specdyn.report import elastic_frequencies

    elastic = elastic_frequencies(model.system)
    dt = (model.t[-1] - model.t[0]) / (model.t.size - 1)
    message = (
        long_step(dt, 2 * np.pi / elastic.min()) if elastic is not None and elastic.size else None
    )
    if message is not None:
        print(f"specdyn: warning: {model.path}: {message}", file=sys.stderr)


def write_plot(path: Path, response, dofs, units, relative: bool, file_format: str) -> None:
    """The plot of u, v, a at `dofs` of `response` to `path` (`file_format`: png, pdf, svg)."""
    from specdyn.plotting import _pyplot, plot_response

    plt = _pyplot()
    fig = plot_response(response, quantities="uva", dofs=dofs, units=units)
    if relative:
        fig.axes[0].set_title(f"response relative to the ground ({response.method})")
    try:
        fig.savefig(path, dpi=110, format=file_format)
    finally:
        plt.close(fig)
