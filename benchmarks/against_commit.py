"""The run of record's cases, timed on the code of a commit and on the working tree in turn.

    python benchmarks/against_commit.py                  # against 2cf6536, 5 repeats each
    python benchmarks/against_commit.py --commit 9a26001 --repeats 7

Ratios measured on different machines do not compare (the FFT floor alone moves by a factor
of two between processors), so this program measures both codes on this machine, in the same
run: the commit is checked out in a temporary git worktree, and each repeat runs one fresh
subprocess per tree (old, new, old, new, ...), each importing specdyn from its own ``src``
through PYTHONPATH. The same timing code (this file) runs both trees; each reported time is
the minimum over all repeats of that tree. Only API that both trees have is called (the
truncation keyword is looked up: ``modes=`` in older trees, ``n_modes=`` in newer ones).

Accuracy: the responses of both trees against the same reference (lsim, first-order hold,
exact for straight lines between samples), computed here, and old against new (they must
agree to 1e-12).
"""

from __future__ import annotations

import argparse
import inspect
import json
import os
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np
import scipy
import scipy.fft
import scipy.signal
import scipy.sparse
from machine import machine_line

ROOT = Path(__file__).resolve().parent.parent
WORKTREE = Path("/tmp/rec2cf")
SIZES = (2**12, 2**16, 2**20)
BATCH, BATCH_SAMPLES = 256, 4096
N_CASE4 = 2**16
AGREE = 1e-12

# (key, label, run of record on the Intel Xeon, which way is better)
ROWS = [
    *[
        (f"trig/floor {n}", f"Case 1, N = {n}: sam trig / FFT floor", rec, "lower")
        for n, rec in zip(SIZES, (4.16, 1.83, 1.31))
    ],
    *[
        (f"foh/floor {n}", f"Case 1, N = {n}: sam foh / FFT floor", rec, "lower")
        for n, rec in zip(SIZES, (4.18, 1.77, 1.32))
    ],
    (
        "memory trig",
        f"Case 1, N = {SIZES[-1]}, new System: trig peak memory / returned",
        None,
        "lower",
    ),
    (
        "memory foh",
        f"Case 1, N = {SIZES[-1]}, new System: foh peak memory / returned",
        None,
        "lower",
    ),
    ("batch trig/floor", "Case 2: sam trig batch / FFT floor", 2.28, "lower"),
    ("batch foh/floor", "Case 2: sam foh batch / FFT floor", 2.17, "lower"),
    ("loop/batch", "Case 2: trig one record at a time / batch", 2.3, "higher"),
    ("classical/floor", f"Case 4, N = {N_CASE4}: warm trig classical / FFT floor", 1.86, "lower"),
    ("non-classical/classical", "Case 4: non-classical / classical (warm trig)", 1.11, "lower"),
    ("top/all trig", "Case 4: 2000-dof chain, 30 modes, trig: dofs=[top] / all", 0.057, "lower"),
    ("top/all foh", "Case 4: 2000-dof chain, 30 modes, foh: dofs=[top] / all", None, "lower"),
    ("lsim/foh", f"lsim / sam foh, N = {SIZES[1]}", 40.7, "higher"),
]
# run of record's memory column is the larger of trig and foh: 2.89 at 2^20
RECORD_MEMORY = 2.89


def paired_min(*runs, repeats: int) -> list[float]:
    """Minimum times of several calls measured in turn (a, b, c, a, b, c, ...)."""
    for run in runs:
        run()  # warm-up: plans, FFT plans, caches
    best = [np.inf] * len(runs)
    for _ in range(repeats):
        for k, run in enumerate(runs):
            start = time.perf_counter()
            run()
            best[k] = min(best[k], time.perf_counter() - start)
    return best


def peak_memory(run) -> int:
    tracemalloc.start()
    try:
        run()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def fft_floor(f):
    n = f.shape[-1]
    spectrum = scipy.fft.rfft(f, axis=-1)
    return scipy.fft.irfft(spectrum, n=n, axis=-1), scipy.fft.irfft(spectrum, n=n, axis=-1)


def paper_force(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Case 1's grid and force (as benchmarks/run.py: T = 5 s, seed n)."""
    return np.arange(n) * (5.0 / n), np.random.default_rng(n).standard_normal((3, n))


def case4_matrices():
    P = np.array([[3.0, -2, 0], [-2, 3, -1], [0, -1, 3]])
    M3 = np.diag([10.0, 10, 5])
    return (M3, 40 * P, 1000 * P), (M3, np.diag([40.0, 0, 0]) + 4 * P, 1000 * P)


def chain_matrices(n: int = 2000):
    K = scipy.sparse.diags(
        [np.full(n, 2e6), np.full(n - 1, -1e6), np.full(n - 1, -1e6)], [0, 1, -1], format="csr"
    )
    M = scipy.sparse.identity(n, format="csr")
    return M, 0.02 * M, K


def worker(src: str, out: str, keep: bool) -> None:
    """One tree's measurements: times as JSON on stdout, responses into `out` if `keep`."""
    import specdyn as sd
    from specdyn import paper

    if not Path(sd.__file__).resolve().is_relative_to(Path(src).resolve()):
        raise SystemExit(f"specdyn imported from {sd.__file__}, not from {src}")
    truncation = "n_modes" if "n_modes" in inspect.signature(sd.System).parameters else "modes"
    times: dict[str, float] = {}
    arrays: dict[str, np.ndarray] = {}
    system = paper.paper_system()
    u0, v0 = paper.paper_initial_conditions()
    arrays["M"], arrays["C"], arrays["K"] = (np.asarray(x) for x in (system.M, system.C, system.K))
    for n in SIZES:
        t, f = paper_force(n)
        trig, foh, floor = paired_min(
            lambda: sd.solve(system, t, f, u0, v0, interpolation="trig"),
            lambda: sd.solve(system, t, f, u0, v0, interpolation="foh"),
            lambda: fft_floor(f),
            repeats=7 if n < 2**20 else 3,
        )
        times |= {f"trig {n}": trig, f"foh {n}": foh, f"floor {n}": floor}
        if keep:
            for reading in ("trig", "foh"):
                arrays[f"{reading} {n}"] = sd.solve(system, t, f, u0, v0, interpolation=reading).u
        if n == SIZES[-1]:  # on a new System: the plans are made (and counted) here
            returned = 3 * f.nbytes
            for reading in ("trig", "foh"):
                times[f"memory {reading}"] = (
                    peak_memory(
                        lambda: sd.solve(paper.paper_system(), t, f, u0, v0, interpolation=reading)
                    )
                    / returned
                )
        if n == SIZES[1]:
            A, B = system.state_matrices
            lti = scipy.signal.StateSpace(A, B, np.eye(6), np.zeros((6, 3)))
            x0 = np.concatenate([u0, v0])
            times["lsim"], times["foh paired"] = paired_min(
                lambda: scipy.signal.lsim(lti, f.T, t, X0=x0),
                lambda: sd.solve(system, t, f, u0, v0, interpolation="foh"),
                repeats=3,
            )
    # Case 2
    tb = np.arange(BATCH_SAMPLES) * (5.0 / BATCH_SAMPLES)
    forces = np.random.default_rng(1).standard_normal((BATCH, 3, BATCH_SAMPLES))
    times["batch trig"], times["batch foh"], times["batch floor"] = paired_min(
        lambda: sd.solve(system, tb, forces, interpolation="trig"),
        lambda: sd.solve(system, tb, forces, interpolation="foh"),
        lambda: fft_floor(forces),
        repeats=5,
    )
    times["loop trig"], times["batch trig paired"] = paired_min(
        lambda: [sd.solve(system, tb, f, interpolation="trig") for f in forces],
        lambda: sd.solve(system, tb, forces, interpolation="trig"),
        repeats=3,
    )
    if keep:
        arrays["batch foh"] = sd.solve(system, tb, forces, interpolation="foh").u
    # Case 4: warm classical / floor, non-classical / classical, each pair in turn
    t4, f4 = (
        np.arange(N_CASE4) * (5 / N_CASE4),
        np.random.default_rng(0).standard_normal((3, N_CASE4)),
    )
    classical, non_classical = (sd.System(*m) for m in case4_matrices())
    times["classical"], times["floor 4"] = paired_min(
        lambda: sd.solve(classical, t4, f4, interpolation="trig"),
        lambda: fft_floor(f4),
        repeats=9,
    )
    times["classical again"], times["non-classical"] = paired_min(
        lambda: sd.solve(classical, t4, f4, interpolation="trig"),
        lambda: sd.solve(non_classical, t4, f4, interpolation="trig"),
        repeats=9,
    )
    if keep:
        arrays["classical"] = sd.solve(classical, t4, f4, interpolation="trig").u
        arrays["non-classical"] = sd.solve(non_classical, t4, f4, interpolation="trig").u
    # Case 4: the truncated chain's output rows
    Mt, Ct, Kt = chain_matrices()
    truncated = sd.System(Mt, Ct, Kt, **{truncation: 30})
    tt = np.arange(2048) * 1e-3
    ft = np.random.default_rng(2).standard_normal((Mt.shape[0], 2048))
    top = [Mt.shape[0] - 1]
    # the default reading changed (trig in 2cf6536, foh later): each named, so both trees agree
    for reading in ("trig", "foh"):
        times[f"all dofs {reading}"], times[f"top {reading}"] = paired_min(
            lambda: sd.solve(truncated, tt, ft, interpolation=reading),
            lambda: sd.solve(truncated, tt, ft, dofs=top, interpolation=reading),
            repeats=3,
        )
        if keep:
            arrays[f"chain all top {reading}"] = sd.solve(
                truncated, tt, ft, interpolation=reading
            ).u[-1]
            arrays[f"chain top {reading}"] = sd.solve(
                truncated, tt, ft, dofs=top, interpolation=reading
            ).u[-1]
    if keep:
        np.savez(out, **arrays)
    print(json.dumps(times))


def ratios(t: dict[str, float]) -> dict[str, float]:
    r = {
        f"{reading}/floor {n}": t[f"{reading} {n}"] / t[f"floor {n}"]
        for n in SIZES
        for reading in ("trig", "foh")
    }
    return r | {
        "memory trig": t["memory trig"],
        "memory foh": t["memory foh"],
        "batch trig/floor": t["batch trig"] / t["batch floor"],
        "batch foh/floor": t["batch foh"] / t["batch floor"],
        "loop/batch": t["loop trig"] / t["batch trig paired"],
        "classical/floor": t["classical"] / t["floor 4"],
        "non-classical/classical": t["non-classical"] / t["classical again"],
        "top/all trig": t["top trig"] / t["all dofs trig"],
        "top/all foh": t["top foh"] / t["all dofs foh"],
        "lsim/foh": t["lsim"] / t["foh paired"],
    }


def lsim_reference(M, C, K, t, f, u0=None, v0=None):
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    B = np.vstack([np.zeros((n, n)), np.linalg.inv(M)])
    x0 = None if u0 is None else np.concatenate([u0, v0])
    lti = scipy.signal.StateSpace(A, B, np.eye(2 * n)[:n], np.zeros((n, n)))
    return scipy.signal.lsim(lti, f.T, t, X0=x0)[1].T


def error(u, reference) -> float:
    return float(np.abs(u - reference).max() / np.abs(reference).max())


def accuracy(old: dict, new: dict) -> dict[str, str]:
    """Per row: 'old error, new error vs reference; old vs new' (reference: lsim, foh)."""
    M, C, K = new["M"], new["C"], new["K"]
    if not all(np.array_equal(old[k], new[k]) for k in "MCK"):
        raise SystemExit("the two trees' paper systems differ")
    u0, v0 = np.array([1e-3, 0.0, 0.0]), np.array([0.0, 1e-3, 0.0])  # Eq. (64)
    cells = {}

    def cell(key, reference):
        agree = error(old[key], new[key])
        text = f"old {error(old[key], reference):.1e}, new {error(new[key], reference):.1e}; "
        text += f"old vs new {agree:.1e}" + ("" if agree <= AGREE else " (DISAGREE)")
        return text

    for n in SIZES:
        t, f = paper_force(n)
        reference = lsim_reference(M, C, K, t, f, u0, v0)
        for reading in ("trig", "foh"):
            cells[f"{reading}/floor {n}"] = cell(f"{reading} {n}", reference)
        if n == SIZES[1]:
            cells["lsim/foh"] = cells[f"foh/floor {n}"]
    tb = np.arange(BATCH_SAMPLES) * (5.0 / BATCH_SAMPLES)
    forces = np.random.default_rng(1).standard_normal((BATCH, 3, BATCH_SAMPLES))
    reference = np.stack([lsim_reference(M, C, K, tb, f) for f in forces])
    cells["batch foh/floor"] = cell("batch foh", reference)
    t4, f4 = (
        np.arange(N_CASE4) * (5 / N_CASE4),
        np.random.default_rng(0).standard_normal((3, N_CASE4)),
    )
    for key, matrices in zip(("classical", "non-classical"), case4_matrices()):
        row = "classical/floor" if key == "classical" else "non-classical/classical"
        cells[row] = cell(key, lsim_reference(*matrices, t4, f4))
    # no independent reference for the truncated chain: its top row from all dofs
    for reading in ("trig", "foh"):
        top, every = f"chain top {reading}", f"chain all top {reading}"
        cells[f"top/all {reading}"] = (
            f"top vs all-dofs top row: old {error(old[top], old[every]):.1e}, "
            f"new {error(new[top], new[every]):.1e}; old vs new {error(old[top], new[top]):.1e}"
        )
    return cells


def run_tree(src: Path, out: Path, keep: bool) -> dict[str, float]:
    env = dict(os.environ, PYTHONPATH=str(src))
    command = [sys.executable, str(Path(__file__).resolve()), "--worker", str(src), str(out)]
    if keep:
        command.append("--keep")
    done = subprocess.run(command, env=env, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise SystemExit(f"worker on {src} failed:\n{done.stderr}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--commit", default="2cf6536")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--worker", nargs=2, metavar=("SRC", "OUT"), help=argparse.SUPPRESS)
    parser.add_argument("--keep", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker:
        worker(*args.worker, args.keep)
        return 0
    if args.repeats < 1:
        parser.error("`--repeats` must be at least 1")
    subprocess.run(
        ["git", "-C", str(ROOT), "worktree", "add", "--detach", str(WORKTREE), args.commit],
        check=True,
        capture_output=True,
    )
    trees = {"old": WORKTREE / "src", "new": ROOT / "src"}
    loads = [os.getloadavg()]
    try:
        with tempfile.TemporaryDirectory() as scratch:
            best: dict[str, dict[str, float]] = {"old": {}, "new": {}}
            for repeat in range(args.repeats):
                for name, src in trees.items():
                    times = run_tree(src, Path(scratch) / f"{name}.npz", keep=repeat == 0)
                    for key, value in times.items():
                        best[name][key] = min(best[name].get(key, np.inf), value)
                loads.append(os.getloadavg())
                print(
                    f"repeat {repeat + 1}/{args.repeats} done, load {loads[-1][0]:.2f}",
                    file=sys.stderr,
                    flush=True,
                )
            old = dict(np.load(Path(scratch) / "old.npz"))
            new = dict(np.load(Path(scratch) / "new.npz"))
            cells = accuracy(old, new)
    finally:
        subprocess.run(
            ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(WORKTREE)], check=False
        )
    r_old, r_new = ratios(best["old"]), ratios(best["new"])
    print(machine_line())
    print()
    print(
        f"old: {args.commit} (git worktree, PYTHONPATH={trees['old']}); new: the working tree "
        f"(PYTHONPATH={trees['new']}); {args.repeats} repeats, one subprocess per tree per "
        "repeat, in turn (old, new, ...); each time the minimum over the repeats of its tree and "
        "over the calls (timed in turn with its pair) inside each; load average (1 min) "
        f"{min(x[0] for x in loads):.2f}-{max(x[0] for x in loads):.2f}."
    )
    print()
    print("| case | better | run of record (Xeon) | old | new | new / old | accuracy (vs lsim) |")
    print("|---|---|---|---|---|---|---|")
    for key, label, record, better in ROWS:
        if key.startswith("memory"):
            record = RECORD_MEMORY  # the larger of trig and foh in the run of record
        print(
            f"| {label} | {better} | {'' if record is None else f'{record:g}'} | "
            f"{r_old[key]:.3f} | {r_new[key]:.3f} | {r_new[key] / r_old[key]:.2f} | "
            f"{cells.get(key, '')} |"
        )
    print()
    floors = ", ".join(
        f"N = {n}: old {1e3 * best['old'][f'floor {n}']:.2f}, "
        f"new {1e3 * best['new'][f'floor {n}']:.2f}"
        for n in SIZES
    )
    print(f"FFT floor (ms, the same numpy code in both processes): {floors}")
    print()
    print("Minimum times behind the ratios (ms; memory rows are ratios):")
    print()
    print("| timed | old | new | new / old |")
    print("|---|---|---|---|")
    for key in best["new"]:
        scale = 1.0 if key.startswith("memory") else 1e3
        a, b = scale * best["old"][key], scale * best["new"][key]
        print(f"| {key} | {a:.2f} | {b:.2f} | {b / a:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
