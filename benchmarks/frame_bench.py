"""Frames: the FRF against a per-frequency dense loop, and a time response against its FRF
at the same bins (a program, not a timed test).

A plane frame of `STOREYS` storeys and `BAYS` bays of beams (3 dofs per free node): its
receptance to one load pattern at 4096 frequencies

- by `Frame.frf(omega, load)` (D assembled for all frequencies by one product, solved for
  the load column only: LAPACK's banded LU on the dofs renumbered by reverse Cuthill-McKee,
  `specdyn.frame_assembly`), against
- a loop over the frequencies that assembles D(i w) and solves it densely with
  `scipy.linalg.solve`, one frequency at a time (what a per-frequency spectral-element
  code does), timed on every LOOP_STRIDE-th frequency and scaled to all of them;

and ``sd.solve(frame, t, force)`` (the frame's window, `specdyn.frame_window`) on a record
whose padded period has 4096 bins: its cost over the FRF's, the number of band solves it
made (band 0 and two per pair of alias bands, each as large as the FRF: one banded LU of
D per bin), and its error estimate. FRF and time response are timed in turn, twice each,
in the same run (the best of each kept: the machine may be shared). The accuracy of the
window is checked on a small frame (2 x 2) against the SAM's general path on the frame's
System (an independent computation of the same exact response).

Run: ``python benchmarks/frame_bench.py [storeys bays]`` (default 10 x 9: 300 dofs).
"""

import sys
import time
import warnings

import numpy as np
import scipy
import scipy.linalg
from machine import machine_line

import specdyn as sd

SIZES = [int(x) for x in sys.argv[1:] if x.isdigit()]
STOREYS, BAYS = SIZES if len(SIZES) == 2 else (10, 9)
BINS = 4096
LOOP_STRIDE = 16


def build(storeys: int, bays: int) -> sd.Frame:
    frame = sd.Frame()
    column = dict(E=210e9, A=5.38e-3, I=5.79e-5, rho=7850.0)
    beam = dict(E=210e9, A=7.81e-3, I=1.93e-4, rho=7850.0)
    grid = {}
    for level in range(storeys + 1):
        for k in range(bays + 1):
            fix = "ux uy rz" if level == 0 else ""
            grid[level, k] = frame.node(4.0 * k, 3.0 * level, fix=fix)
    for level in range(1, storeys + 1):
        for k in range(bays + 1):
            frame.beam(grid[level - 1, k], grid[level, k], **column)
        for k in range(bays):
            frame.beam(grid[level, k], grid[level, k + 1], **beam)
    return frame


def record(n_dof: int, index: int, n_t: int, dt: float):
    t = np.arange(n_t) * dt
    force = np.zeros((n_dof, n_t))
    force[index] = np.sin(2 * np.pi * 5.0 * t) * (t < 0.2)
    return t, force


def main() -> None:
    frame = build(STOREYS, BAYS)
    n = frame.n_dof
    load = np.zeros(n)
    corner = frame.dof(STOREYS * (BAYS + 1) + BAYS, "ux")  # the roof's corner
    load[corner] = 1.0
    omega = np.linspace(0.0, 2 * np.pi * 200.0, BINS)

    def vectorised():
        return frame.frf(omega, load)

    some = omega[::LOOP_STRIDE]

    def looped():
        out = np.empty((some.size, n), dtype=complex)
        for k, w in enumerate(some):
            out[k] = scipy.linalg.solve(frame.dynamic_stiffness(1j * w), load)
        return out

    start = time.perf_counter()
    reference = looped()
    slow = (time.perf_counter() - start) * LOOP_STRIDE
    result = vectorised()[::LOOP_STRIDE]
    scale = np.abs(reference).max(axis=1, keepdims=True)
    difference = float((np.abs(result - reference) / scale).max())

    # a time response whose padded period has BINS bins (`frame_window.PAD_FACTOR`)
    n_t = BINS
    t, force = record(n, corner, n_t, 2.5e-4)

    def respond():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            return sd.solve(frame, t, force, dofs=[corner])

    fast, solve_time, fast_cpu, solve_cpu = (np.inf,) * 4
    for _ in range(2):  # in turn, the best of each (wall and this process's CPU time)
        start, cpu = time.perf_counter(), time.process_time()
        vectorised()
        fast = min(fast, time.perf_counter() - start)
        fast_cpu = min(fast_cpu, time.process_time() - cpu)
        start, cpu = time.perf_counter(), time.process_time()
        res = respond()
        solve_time = min(solve_time, time.perf_counter() - start)
        solve_cpu = min(solve_cpu, time.process_time() - cpu)
    print(machine_line())
    print(f"frame: {STOREYS} storeys x {BAYS} bays, {n} dofs, {BINS} frequencies")
    print(
        f"FRF {fast:.3f} s, per-frequency dense loop {slow:.3f} s (timed on {some.size} "
        f"frequencies, scaled): {slow / fast:.1f}x faster; largest difference "
        f"{difference:.1e} of the response's size"
    )
    peak = np.abs(res.u).max()
    bands = 1 + 2 * res.info["bands"]
    print(
        f"time response {n_t} samples, {res.info['N'] // 2} bins ({res.info['bands']} "
        f"pairs of alias bands, estimate {res.info['error_estimate'] / peak:.1e} of the "
        f"peak): {solve_time:.3f} s = {solve_time / fast:.1f}x its FRF; {bands} band "
        f"solves of the FRF's size, {solve_time / fast / bands:.2f}x the FRF each (CPU "
        f"time: {solve_cpu:.3f} s = {solve_cpu / fast_cpu:.1f}x the FRF's {fast_cpu:.3f} s)"
    )

    # accuracy: the window against the general path on a small frame
    small = build(2, 2)
    top = small.dof(2 * 3 + 2, "ux")
    t, force = record(small.n_dof, top, 1024, 1e-3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        window = sd.solve(small, t, force)
        general = sd.solve(small.system(), t, force)
    peak = np.abs(general.u).max()
    gap = np.abs(window.u - general.u).max() / peak
    print(
        f"2 x 2 frame, 1024 samples: the window and the general path differ by {gap:.1e} "
        f"of the peak (estimates {window.info['error_estimate'] / peak:.1e} and "
        f"{general.info['error_estimate'] / peak:.1e})"
    )


if __name__ == "__main__":
    main()
