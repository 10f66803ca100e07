"""``specdyn info``: a model's modes and damping, and advice on its record's step and period."""

from __future__ import annotations

import argparse


def run(args: argparse.Namespace) -> int:
    """Run ``specdyn info``; return the exit code."""
    from specdyn import io
    from specdyn.frame import Frame
    from specdyn.report import advice, frame_summary

    model = io.read_model(args.model)
    print(f"model: {args.model}")
    system = model.system
    print(frame_summary(system) if isinstance(system, Frame) else system.summary())
    for note in model.notes:
        print(note)
    print(advice(model.system, model.t))
    return 0
