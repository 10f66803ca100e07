"""specdyn against its peers, timed in the same run, with the accuracy of each.

    python benchmarks/run.py            # the full run (a few minutes on 2 cores)
    python benchmarks/run.py --quick    # smaller sizes, to check that it runs

Peers: scipy.signal.lsim (first-order hold), python-control forced_response (when
installed), scipy.integrate.solve_ivp (RK45), specdyn's RK4 and Newmark (fixed-step loops),
and the FFT floor: one rfft and two irfft of the same force array. Accuracy is the largest
error over the dofs against an exact reference, relative to the largest |u| of the reference.
Each time is the median of repeated calls after one warm-up call; specdyn and the FFT floor
are timed in turn (a, b, a, b, ...), 7 times each, so that their ratio compares like with like.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import multiprocessing
import statistics
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np
import scipy
import scipy.fft
import scipy.integrate
import scipy.signal
import scipy.sparse
import scipy.sparse.linalg

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "src"))
from machine import machine_line as machine_line_of  # noqa: E402

import specdyn as sd  # noqa: E402
from specdyn import paper  # noqa: E402
from specdyn._exact import foh_coefficients  # noqa: E402

try:
    import control
except ImportError:  # optional peer
    control = None

LINES: list[str] = []


def say(text: str = "") -> None:
    print(text, flush=True)
    LINES.append(text)


def median_time(run, budget: float = 1.0, repeats: int = 7) -> float:
    run()  # warm-up: imports, caches, FFT plans
    times = []
    while len(times) < 3 or (len(times) < repeats and sum(times) < budget):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def paired_times(*runs, repeats: int = 7) -> list[float]:
    """Median times of several calls measured in turn (a, b, c, a, b, c, ...), so that each
    sees the same state of the machine; the ratios of these are what the targets compare."""
    for run in runs:
        run()  # warm-up
    times = [[] for _ in runs]
    for _ in range(repeats):
        for run, store in zip(runs, times):
            start = time.perf_counter()
            run()
            store.append(time.perf_counter() - start)
    return [statistics.median(store) for store in times]


def peak_memory(run) -> int:
    tracemalloc.start()
    try:
        run()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def error(u, reference) -> float:
    return float(np.abs(u - reference).max() / np.abs(reference).max())


def machine_line() -> str:
    """The machine line, with python-control's version (a peer here)."""
    return machine_line_of(f"python-control {control.__version__ if control else 'not installed'}")


def state_space(system):
    A, B = system.state_matrices
    n = system.n_dof
    return A, B, np.eye(2 * n)[:n], np.zeros((n, n))


def fft_floor(f):
    n = f.shape[-1]
    spectrum = scipy.fft.rfft(f, axis=-1)
    return scipy.fft.irfft(spectrum, n=n, axis=-1), scipy.fft.irfft(spectrum, n=n, axis=-1)


def rk4_loop(A, B, f, dt, x0):
    """A hand-written RK4 loop with the force linearly interpolated at the half steps."""
    x = x0.copy()
    out = np.empty((x0.size, f.shape[1]))
    out[:, 0] = x
    b = B @ f
    for i in range(f.shape[1] - 1):
        b0, b1 = b[:, i], b[:, i + 1]
        bm = 0.5 * (b0 + b1)
        k1 = A @ x + b0
        k2 = A @ (x + 0.5 * dt * k1) + bm
        k3 = A @ (x + 0.5 * dt * k2) + bm
        k4 = A @ (x + dt * k3) + b1
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out[:, i + 1] = x
    return out


def paper_size(n, slow_up_to):
    """Case 1 at one N: (table rows, timings). Run in a fresh process for each N."""
    system = paper.paper_system()
    u0, v0 = paper.paper_initial_conditions()
    A, B, _, _ = state_space(system)
    lti = scipy.signal.StateSpace(A, B, np.eye(6), np.zeros((6, 3)))
    t = np.arange(n) * (paper.PERIOD / n)
    dt = t[1]
    f = np.random.default_rng(n).standard_normal((3, n))
    x0 = np.concatenate([u0, v0])
    trig, foh, floor = paired_times(
        lambda: sd.solve(system, t, f, u0, v0, interpolation="trig"),
        lambda: sd.solve(system, t, f, u0, v0, interpolation="foh"),
        lambda: fft_floor(f),
    )
    reference = scipy.signal.lsim(lti, f.T, t, X0=x0)[1][:, :3].T
    u_trig = sd.solve(system, t, f, u0, v0, interpolation="trig").u
    u_foh = sd.solve(system, t, f, u0, v0, interpolation="foh").u
    returned = u_trig.nbytes * 3
    # on a new System, so that the per-grid factors it keeps are made (and counted) here;
    # the larger of the two readings' (the holds keep one more factor per mode and bin)
    peaks = [
        peak_memory(lambda: sd.solve(paper.paper_system(), t, f, u0, v0, interpolation=reading))
        for reading in ("trig", "foh")
    ]
    memory = max(peaks) / returned
    cold = median_time(
        lambda: sd.solve(paper.paper_system(), t, f, u0, v0, interpolation="trig"), repeats=3
    )
    results = {"trig": trig, "foh": foh, "floor": floor, "memory": memory, "cold": cold}

    peers = [("lsim (foh)", lambda: scipy.signal.lsim(lti, f.T, t, X0=x0)[1][:, :3].T)]
    if control is not None and n <= slow_up_to:
        plant = control.ss(A, B, np.eye(6), np.zeros((6, 3)))
        peers.append(
            (
                "control forced_response",
                lambda: control.forced_response(plant, T=t, U=f, X0=x0).outputs[:3],
            )
        )
    if n <= 2**12:  # solve_ivp takes seconds per call already

        def rk45():
            def rhs(s, x):
                return A @ x + B @ np.array([np.interp(s, t, row) for row in f])

            return scipy.integrate.solve_ivp(
                rhs, (t[0], t[-1]), x0, t_eval=t, rtol=1e-8, atol=1e-12
            ).y[:3]

        peers.append(("solve_ivp RK45 rtol 1e-8", rk45))
    if n <= slow_up_to:
        peers.append(("RK4 loop, step dt", lambda: rk4_loop(A, B, f, dt, x0)[:3]))
        peers.append(
            (
                "specdyn newmark (avg. accel.)",
                lambda: sd.solve(system, t, f, u0, v0, method="newmark").u,
            )
        )
    rows = []
    for k, (name, run) in enumerate(peers):
        u_peer = run()
        if name.startswith("solve_ivp"):  # seconds per call: once is enough
            seconds, peer_trig, peer_foh = median_time(run, repeats=1), trig, foh
        else:  # timed in turn with the SAM, so that the ratio compares like with like
            seconds, peer_trig, peer_foh = paired_times(
                run,
                lambda: sd.solve(system, t, f, u0, v0, interpolation="trig"),
                lambda: sd.solve(system, t, f, u0, v0, interpolation="foh"),
                repeats=5,
            )
        results[name] = (seconds, seconds / peer_trig, seconds / peer_foh)
        first = k == 0
        cells = [
            str(n) if first else "",
            f"{1e3 * trig:.2f}" if first else "",
            f"{1e3 * foh:.2f}" if first else "",
            f"{1e3 * floor:.2f}" if first else "",
            f"{trig / floor:.2f}" if first else "",
            f"{foh / floor:.2f}" if first else "",
            name,
            f"{1e3 * seconds:.1f}",
            f"{seconds / peer_trig:.1f}",
            f"{seconds / peer_foh:.1f}",
            f"{error(u_peer, reference):.1e}",
            f"{error(u_trig, reference):.1e}" if first else "",
            f"{error(u_foh, reference):.1e}" if first else "",
            f"{memory:.2f}" if first else "",
            f"{1e3 * cold:.2f}" if first else "",
        ]
        rows.append("| " + " | ".join(cells) + " |")
    return rows, results


def paper_cases(sizes, slow_up_to):
    say("## Case 1: the paper's 3-dof system, random force on every dof")
    say()
    say(
        "Force: standard normal samples on all three dofs, T = 5 s, the paper's initial "
        "conditions. Exact reference: lsim (first-order hold is exact for straight lines "
        "between samples); 'trig' reads the same samples as their trigonometric interpolant, "
        "so its difference from the reference is that of the interpolation, not an error of "
        "the solver. Ratios: peer time / specdyn time (trig, foh), each peer timed in turn with "
        "the SAM. Each N runs in a fresh process, so that one size's memory does not slow the "
        "next. The SAM keeps its plans (the per-mode, per-bin factors of a system on a grid, "
        "like FFT plans) in its plan cache; the last column is the time of a solve on a new "
        "System (plans made afresh), and the memory column is measured on such a solve."
    )
    say()
    say(
        "| N | sam trig (ms) | sam foh (ms) | FFT floor (ms) | trig / floor | foh / floor "
        "| peer | peer (ms) | peer / trig | peer / foh | peer error | sam trig error "
        "| sam foh error | sam peak memory / returned (larger of trig, foh) | sam trig, new System (ms) |"
    )
    say("|" + "---|" * 15)
    results = {}
    context = multiprocessing.get_context("spawn")
    for n in sizes:
        with concurrent.futures.ProcessPoolExecutor(1, mp_context=context) as pool:
            rows, results[n] = pool.submit(paper_size, n, slow_up_to).result()
        for row in rows:
            say(row)
    say()
    return results


def batch_case(batch, samples):
    say(f"## Case 2: a batch of {batch} records, 3 dofs, {samples} samples each")
    say()
    system = paper.paper_system()
    t = np.arange(samples) * (paper.PERIOD / samples)
    forces = np.random.default_rng(1).standard_normal((batch, 3, samples))
    A, B, _, _ = state_space(system)
    lti = scipy.signal.StateSpace(A, B, np.eye(6), np.zeros((6, 3)))
    trig, foh, floor = paired_times(
        lambda: sd.solve(system, t, forces, interpolation="trig"),
        lambda: sd.solve(system, t, forces, interpolation="foh"),
        lambda: fft_floor(forces),
    )
    one_by_one = median_time(
        lambda: [sd.solve(system, t, f, interpolation="trig") for f in forces], repeats=3
    )
    lsim_all = median_time(
        lambda: [scipy.signal.lsim(lti, f.T, t)[1] for f in forces], budget=5.0, repeats=3
    )
    batched = sd.solve(system, t, forces, interpolation="foh").u
    reference = np.stack([scipy.signal.lsim(lti, f.T, t)[1][:, :3].T for f in forces])
    returned = batched.nbytes * 3
    peaks = [
        peak_memory(lambda: sd.solve(paper.paper_system(), t, forces, interpolation=reading))
        for reading in ("trig", "foh")
    ]
    memory = max(peaks) / returned
    say("| what | time (ms) | ratio |")
    say("|---|---|---|")
    say(f"| sam trig, batch in one pass | {1e3 * trig:.1f} | {trig / floor:.2f} x FFT floor |")
    say(f"| sam foh, batch in one pass | {1e3 * foh:.1f} | {foh / floor:.2f} x FFT floor |")
    say(f"| FFT floor (rfft + 2 irfft of the batch array) | {1e3 * floor:.1f} | 1 |")
    say(
        f"| sam trig, one record at a time | {1e3 * one_by_one:.1f} | {one_by_one / trig:.1f} x batch |"
    )
    say(
        f"| lsim (foh), one record at a time | {1e3 * lsim_all:.1f} | {lsim_all / foh:.1f} x sam foh batch |"
    )
    say()
    say(
        f"sam foh batch error against lsim: {error(batched, reference):.1e}; "
        f"peak traced memory / returned arrays (larger of trig, foh): {memory:.2f}"
    )
    say()
    return {"trig": trig, "foh": foh, "floor": floor}


def chain_case(n_dof, n_modes, samples):
    say(f"## Case 3: a {n_dof}-dof chain, {n_modes} modes, against a full Newmark run")
    say()
    k, m = 1.0e6, 10.0
    main = np.full(n_dof, 2 * k)
    main[-1] = k
    K = scipy.sparse.diags(
        [main, -k * np.ones(n_dof - 1), -k * np.ones(n_dof - 1)], [0, 1, -1], format="csr"
    )
    M = scipy.sparse.identity(n_dof, format="csr") * m
    C = 0.05 * M + 1.0e-5 * K
    dt = 0.002
    t = np.arange(samples) * dt
    f = np.zeros((n_dof, samples))
    rng = np.random.default_rng(3)
    # a tip force with content well below the 50th mode (about 49 rad/s): noise averaged over 0.5 s
    f[-1] = 1.0e3 * np.convolve(rng.standard_normal(samples), np.ones(250) / 25, mode="same")
    truncated = sd.System(M, C, K, n_modes=n_modes)
    full = sd.System(M, C, K)
    build = median_time(lambda: sd.System(M, C, K, n_modes=n_modes).modes, repeats=3)
    sam = median_time(lambda: sd.solve(truncated, t, f, interpolation="foh"), repeats=3)
    newmark = median_time(lambda: sd.solve(truncated, t, f, method="newmark"), repeats=3)
    exact = sd.solve(full, t, f, method="modal").u  # all modes, exact for straight lines
    u_sam = sd.solve(truncated, t, f, interpolation="foh").u
    u_newmark = sd.solve(truncated, t, f, method="newmark").u
    returned = u_sam.nbytes * 3
    memory_sam = peak_memory(lambda: sd.solve(truncated, t, f, interpolation="foh")) / returned
    memory_newmark = peak_memory(lambda: sd.solve(truncated, t, f, method="newmark")) / returned
    say(
        f"dt = {dt} s, {samples} samples, tip force (smoothed noise), Rayleigh damping; "
        "exact reference: modal superposition of all modes, exact for straight lines between "
        "samples."
    )
    say()
    say("| method | time (ms) | error | peak memory / returned |")
    say("|---|---|---|---|")
    say(f"| eigsh for {n_modes} modes (once per model) | {1e3 * build:.1f} | | |")
    say(
        f"| sam foh, {n_modes} modes + static correction | {1e3 * sam:.1f} | {error(u_sam, exact):.1e} | {memory_sam:.2f} |"
    )
    say(
        f"| newmark (average acceleration), full sparse model | {1e3 * newmark:.1f} | {error(u_newmark, exact):.1e} | {memory_newmark:.2f} |"
    )
    say()
    say(f"newmark / sam: {newmark / sam:.1f}")
    say()
    return {"sam": sam, "newmark": newmark}


def structure_cases(quick: bool) -> dict:
    """Case 4: what the plan structure must keep fast and small (one process, in turn)."""
    say("## Case 4: plans, complex modes, exact loads, sparse models, output rows")
    say()
    results = {}
    P = np.array([[3.0, -2, 0], [-2, 3, -1], [0, -1, 3]])
    M3 = np.diag([10.0, 10, 5])
    n = 2**12 if quick else 2**16
    t = np.arange(n) * (5 / n)
    f = np.random.default_rng(0).standard_normal((3, n))
    classical = sd.System(M3, 40 * P, 1000 * P)
    non_classical = sd.System(M3, np.diag([40.0, 0, 0]) + 4 * P, 1000 * P)
    for s in (classical, non_classical):
        sd.solve(s, t, f, interpolation="trig")  # warm: the plans are made
    # each ratio from its own pair timed in turn (a third solve in between would evict the
    # first one's plans from the processor's caches and time that instead)
    cl, floor = paired_times(
        lambda: sd.solve(classical, t, f, interpolation="trig"), lambda: fft_floor(f), repeats=15
    )
    cl_again, nc = paired_times(
        lambda: sd.solve(classical, t, f, interpolation="trig"),
        lambda: sd.solve(non_classical, t, f, interpolation="trig"),
        repeats=15,
    )
    results["warm"] = cl / floor
    results["non-classical"] = nc / cl_again
    say(
        f"N = {n}, 3 dof, warm (plans kept), each pair timed in turn: sam trig classical "
        f"{1e3 * cl:.2f} ms and FFT floor {1e3 * floor:.2f} ms: classical / floor "
        f"{cl / floor:.2f}; classical {1e3 * cl_again:.2f} ms and non-classical "
        f"{1e3 * nc:.2f} ms: non-classical / classical {nc / cl_again:.2f}"
    )
    say()
    # an exact load with a breakpoint inside every interval
    n_exact = 2**11 if quick else 16384
    te = np.arange(n_exact) * (5 / n_exact)
    rng = np.random.default_rng(0)
    load = sd.PiecewiseLinear(
        te + rng.uniform(0.1, 0.9, n_exact) * (5 / n_exact), rng.standard_normal((3, n_exact))
    )
    exact_time = median_time(
        lambda: sd.solve(classical, te, load, interpolation="exact"), repeats=3
    )
    exact_memory = peak_memory(lambda: sd.solve(classical, te, load, interpolation="exact"))
    reference = sd.solve(classical, te, load, method="statespace")
    exact_error = error(sd.solve(classical, te, load, interpolation="exact").u, reference.u)
    results["exact time"], results["exact memory"] = exact_time, exact_memory / 2**20
    say(
        f"exact load, a breakpoint in every interval, N = {n_exact}: sam {exact_time:.2f} s, "
        f"peak {exact_memory / 2**20:.0f} MiB, error against statespace {exact_error:.1e}"
    )
    say()
    # statespace memory
    nd = 60
    K = (
        np.diag(np.full(nd, 2e4))
        - np.diag(np.full(nd - 1, 1e4), 1)
        - np.diag(np.full(nd - 1, 1e4), -1)
    )
    chain60 = sd.System(np.eye(nd), np.diag(np.linspace(0, 3, nd)), K)
    ts = np.arange(3000) * 1e-3
    fs = np.random.default_rng(1).standard_normal((nd, 3000))
    sd.solve(chain60, ts[:10], fs[:, :10], method="statespace")
    response = sd.solve(chain60, ts, fs, method="statespace")
    returned = response.u.nbytes + response.v.nbytes + response.a.nbytes
    results["statespace memory"] = (
        peak_memory(lambda: sd.solve(chain60, ts, fs, method="statespace")) / returned
    )
    say(
        f"statespace, 60 dof x 3000 samples: peak traced memory / returned arrays "
        f"{results['statespace memory']:.2f}"
    )
    say()
    # newmark on a sparse model given without modes=
    ns = 1500
    k = 1e4
    Ks = scipy.sparse.diags(
        [np.full(ns, 2 * k), np.full(ns - 1, -k), np.full(ns - 1, -k)], [0, 1, -1], format="csr"
    )
    Ms = scipy.sparse.identity(ns, format="csr")
    Cs = 0.01 * Ms + 1e-4 * Ks
    sparse_system = sd.System(Ms, Cs, Ks)
    tn = np.arange(2000) * 1e-3
    fn = np.zeros((ns, 2000))
    fn[-1] = np.sin(30 * tn)
    newmark_time = median_time(lambda: sd.solve(sparse_system, tn, fn, method="newmark"), repeats=3)
    lu = scipy.sparse.linalg.splu((Ks + (0.5 / (0.25 * 1e-3)) * Cs + Ms / (0.25 * 1e-6)).tocsc())

    def bare_loop():
        x = np.zeros(ns)
        for i in range(1999):
            x = lu.solve(fn[:, i + 1] + Ms @ x + Cs @ x)

    bare = median_time(bare_loop, repeats=3)
    results["newmark sparse"] = newmark_time / bare
    say(
        f"newmark, 1500-dof sparse chain without n_modes=, 2000 steps: {newmark_time:.3f} s; a bare "
        f"sparse-LU loop of the same steps {bare:.3f} s; ratio {newmark_time / bare:.1f}"
    )
    say()
    # output rows of a truncated model
    nt = 2000
    Kt = scipy.sparse.diags(
        [np.full(nt, 2e6), np.full(nt - 1, -1e6), np.full(nt - 1, -1e6)], [0, 1, -1], format="csr"
    )
    Mt = scipy.sparse.identity(nt, format="csr")
    truncated = sd.System(Mt, 0.02 * Mt, Kt, n_modes=30)
    tt = np.arange(2048) * 1e-3
    ft = np.random.default_rng(2).standard_normal((nt, 2048))
    sd.solve(truncated, tt, ft, dofs=[nt - 1])
    every, top = paired_times(
        lambda: sd.solve(truncated, tt, ft),
        lambda: sd.solve(truncated, tt, ft, dofs=[nt - 1]),
        repeats=3,
    )
    results["rows"] = top / every
    say(
        f"2000-dof chain, 30 modes, force on every dof, 2048 samples: all dofs {every:.3f} s, "
        f"dofs=[top] {top:.3f} s, ratio {top / every:.3f}"
    )
    say()
    return results


def spectrum_case(quick: bool) -> dict:
    """Case 5: response spectra of El Centro N-S against eqsig, pyrotd and loops."""
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
    from reference import refined_peaks

    say("## Case 5: response spectrum, El Centro 1940 N-S (1559 samples, dt = 0.02 s)")
    say()
    data = np.loadtxt(
        Path(__file__).resolve().parent.parent / "examples" / "elcentro-ns.csv",
        delimiter=",",
        skiprows=1,
    )
    t, ag = data[:, 0], data[:, 1]
    dt = t[1] - t[0]
    count = 40 if quick else 200
    periods = np.logspace(np.log10(0.05), np.log10(5), count)
    zetas = np.array([0.02, 0.05, 0.1])
    check = np.arange(0, count, max(1, count // 12))
    exact = np.array(
        [[refined_peaks(t, ag, periods[j], z, 32, "foh")[0] for j in check] for z in zetas]
    )

    def error(sd_values):  # against the exact peak displacements at the checked periods
        return float(np.max(np.abs(np.asarray(sd_values)[:, check] - exact) / exact))

    rows = []
    spectrum = sd.response_spectrum(t, ag, periods, zetas)
    omega = np.tile(2 * np.pi / periods, zetas.size)
    damping = 2 * np.repeat(zetas, count) * omega

    def recursion():
        """The exact first-order-hold recursion of all oscillators at once, with the
        spectrum's outputs (peaks of |u|, |v|, |a_abs|) taken at the samples only."""
        m = omega.size
        A = np.zeros((m, 2, 2))
        A[:, 0, 1], A[:, 1, 0], A[:, 1, 1] = 1.0, -(omega**2), -damping
        B = np.zeros((m, 2, 1))
        B[:, 1, 0] = 1.0
        phi, g0, g1 = (x[0] for x in foh_coefficients(A, B, np.array([dt])))
        # contiguous coefficient rows: x_{r+1} = Phi x_r + (g0 - g1) f_r + g1 f_{r+1}
        p00, p01, p10, p11 = (np.ascontiguousarray(phi[:, i, j]) for i in (0, 1) for j in (0, 1))
        h0u, h0v = (np.ascontiguousarray(g0[:, i, 0] - g1[:, i, 0]) for i in (0, 1))
        h1u, h1v = (np.ascontiguousarray(g1[:, i, 0]) for i in (0, 1))
        w2 = omega**2
        u, v = np.zeros(m), np.zeros(m)
        peaks = np.zeros((3, m))
        scratch = np.empty(m)
        f = -ag
        for r in range(t.size - 1):
            u, v = (
                p00 * u + p01 * v + h0u * f[r] + h1u * f[r + 1],
                p10 * u + p11 * v + h0v * f[r] + h1v * f[r + 1],
            )
            np.maximum(peaks[0], np.abs(u, out=scratch), out=peaks[0])
            np.maximum(peaks[1], np.abs(v, out=scratch), out=peaks[1])
            np.multiply(w2, u, out=scratch)
            scratch += damping * v
            np.maximum(peaks[2], np.abs(scratch, out=scratch), out=peaks[2])
        return peaks[0].reshape(zetas.size, count)

    # the target's ratio: the two timed in turn
    ours, loop = paired_times(
        lambda: sd.response_spectrum(t, ag, periods, zetas), recursion, repeats=9
    )
    rows.insert(
        0, ("specdyn response_spectrum (exact peaks between samples)", ours, error(spectrum.sd))
    )
    rows.append(
        ("vectorised exact-hold recursion, SD, SV, SA at the samples", loop, error(recursion()))
    )
    per_period = median_time(
        lambda: [
            sd.solve(sd.System(1.0, c, w * w), t, -ag, interpolation="foh")
            for w, c in zip(omega, damping)
        ],
        repeats=1,
    )
    rows.append((f"specdyn solve, one System per oscillator ({omega.size})", per_period, None))
    results = {"ours": ours, "recursion": loop, "error": error(spectrum.sd)}
    try:
        import eqsig.sdof

        eq = median_time(
            lambda: [eqsig.sdof.pseudo_response_spectra(ag, dt, periods, z) for z in zetas],
            repeats=3,
        )
        eq_sd = np.array([eqsig.sdof.pseudo_response_spectra(ag, dt, periods, z)[0] for z in zetas])
        rows.append(("eqsig pseudo_response_spectra (Nigam-Jennings)", eq, error(eq_sd)))
    except ImportError:
        say("(eqsig not installed: pip install '.[bench]')")
    try:
        import pyrotd

        pyrotd.processes = 1
        freqs = 1.0 / periods

        def rotd():
            return [
                pyrotd.calc_spec_accels(dt, ag / 9.80665, freqs, z, osc_type="sd") for z in zetas
            ]

        py = median_time(rotd, repeats=3)
        py_sd = np.array([np.asarray(r["spec_accel"]) * 9.80665 for r in rotd()])
        rows.append(("pyrotd calc_spec_accels (frequency domain, no padding)", py, error(py_sd)))
    except ImportError:
        say("(pyrotd not installed: pip install '.[bench]')")
    say(
        f"{count} log-spaced periods 0.05-5 s x damping 2, 5, 10 %; error: largest relative "
        f"error of SD at {check.size} periods x 3 ratios against the exact continuous peaks "
        "(an independent exact recursion on a 32 times finer grid, parabolic peak)."
    )
    say()
    say("| method | time (ms) | SD error |")
    say("|---|---|---|")
    for name, seconds, err in rows:
        say(f"| {name} | {1e3 * seconds:.1f} | {'' if err is None else f'{err:.1e}'} |")
    say()
    return results


def memory_case(quick: bool) -> dict:
    """Frequency-dependent terms, 3 dofs: the rational path (Maxwell terms in the SAM's
    complex modes) and the general path (the same physics as `FrequencyDependent`, by the
    complex-frequency SAM) against the viscous SAM on the same record, in turn."""
    n = 2**12 if quick else 2**14
    dt = 0.01
    M = np.diag([10.0, 10.0, 5.0])
    pattern = np.array([[3.0, -2.0, 0.0], [-2.0, 3.0, -1.0], [0.0, -1.0, 3.0]])
    C, K = 40.0 * pattern, 1000.0 * pattern
    K1 = 800.0 * np.array([[1.0, -1.0, 0.0], [-1.0, 1.0, 0.0], [0.0, 0.0, 0.0]])
    K2 = np.diag([0.0, 0.0, 1500.0])
    terms = [(K1, 0.02), (K2, 0.15)]
    builders = {
        "viscous": lambda: sd.System(M, C, K),
        "rational": lambda: sd.System(M, C, K, memory=[sd.Maxwell(Kj, tau) for Kj, tau in terms]),
        "general": lambda: sd.System(
            M,
            C,
            K,
            memory=[
                sd.FrequencyDependent(Kj, lambda s, tau=tau: s * tau / (1 + s * tau), 0.0)
                for Kj, tau in terms
            ],
        ),
        # two Maxwell branches (tau, 10 tau) in one g: a law that the surrogate does not fit
        # exactly (a Maxwell term given as g is fitted to round-off, and leaves no remainder)
        "two branches": lambda: sd.System(
            M,
            C,
            K,
            memory=[
                sd.FrequencyDependent(
                    Kj,
                    lambda s, tau=tau: (
                        0.5 * s * tau / (1 + s * tau) + 0.5 * s * 10 * tau / (1 + s * 10 * tau)
                    ),
                    0.0,
                )
                for Kj, tau in terms
            ],
        ),
        "fractional": lambda: sd.System(M, C, K, memory=[sd.Fractional(0.3 * K, 0.05, 0.5)]),
    }
    viscous, rational, general, two_branches, fractional = (
        builders[name]()
        for name in ("viscous", "rational", "general", "two branches", "fractional")
    )
    two_exact = sd.System(
        M, C, K, memory=[sd.Maxwell(0.5 * Kj, x) for Kj, tau in terms for x in (tau, 10 * tau)]
    )
    t = dt * np.arange(n)
    f = np.random.default_rng(5).standard_normal((3, n)) * 50.0
    u0, v0 = np.array([0.01, -0.02, 0.015]), np.array([0.1, 0.0, -0.2])

    def run(system, method="sam"):
        return lambda: sd.solve(system, t, f, u0, v0, method=method, interpolation="foh")

    times = paired_times(
        run(viscous),
        run(rational),
        run(rational, "statespace"),
        run(general),
        run(two_branches),
        run(fractional),
        repeats=3 if quick else 9,
    )
    exact = run(rational, "statespace")()
    sam = run(rational)()
    gen = run(general)()
    two = run(two_branches)()
    two_reference = run(two_exact)()
    frac = run(fractional)()
    # on a new System each time: the plans (the SAM's, the general path's window) made afresh
    cold = {
        name: median_time(lambda build=build: run(build())(), repeats=3)
        for name, build in builders.items()
    }
    say(f"## Frequency-dependent systems: 3 dof, N = {n}, foh, non-zero relaxed ICs")
    say()
    say(
        "Times on one System solved again (its plans kept, as for a second record on the same "
        "model; the targets compare these), and on a new System each time (plans made afresh)."
    )
    say()
    say("| solve | time (ms) | / viscous sam | error (u, of the peak) | new System (ms) |")
    say("|---|---|---|---|---|")
    rows = [
        ("viscous sam (no memory)", times[0], "-", cold["viscous"]),
        (
            "Maxwell x2: sam (rational, exact)",
            times[1],
            f"{error(sam.u, exact.u):.1e} vs statespace",
            cold["rational"],
        ),
        ("Maxwell x2: statespace", times[2], "reference", None),
        (
            "Maxwell x2 as FrequencyDependent: sam (general path)",
            times[3],
            f"{error(gen.u, exact.u):.1e} vs statespace (estimate "
            f"{gen.info['error_estimate'] / np.abs(exact.u).max():.1e}, {gen.info['bands']} bands)",
            cold["general"],
        ),
        (
            "two Maxwell branches in one g: sam (general path)",
            times[4],
            f"{error(two.u, two_reference.u):.1e} vs rational sam (estimate "
            f"{two.info['error_estimate'] / np.abs(two_reference.u).max():.1e}, "
            f"{two.info['bands']} bands)",
            cold["two branches"],
        ),
        (
            "Fractional (alpha 0.5): sam (general path)",
            times[5],
            f"estimate {frac.info['error_estimate'] / np.abs(frac.u).max():.1e}",
            cold["fractional"],
        ),
    ]
    for name, value, accuracy, fresh in rows:
        fresh_ms = "-" if fresh is None else f"{1e3 * fresh:.1f}"
        say(f"| {name} | {1e3 * value:.1f} | {value / times[0]:.1f} | {accuracy} | {fresh_ms} |")
    say()
    return {
        "general": times[3] / times[0],
        "rational": times[1] / times[0],
        "two branches": times[4] / times[0],
        "fractional": times[5] / times[0],
    }


def _rss_peak_mb() -> float:
    """This process's peak resident memory (MiB)."""
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def dask_case(quick: bool) -> dict:
    """Records per second on dask: 20,000 x 3 x 4096 random records generated lazily on a
    2-worker LocalCluster (peaks of u only, never the batch in one process), against a
    local solve of the same records chunk by chunk; and 4000 records already on the workers,
    1 and 2 workers against the in-process numpy batch (timed in turn with the 2 workers)."""
    import dask.array as da
    from distributed import Client, LocalCluster

    from specdyn.lazy import worker_environment

    records, chunk, n_t = (2000, 250, 1024) if quick else (20000, 250, 4096)
    on_workers = 400 if quick else 4000
    system = sd.System.shear_building([2e4, 2e4, 1.5e4], [4e7, 3e7, 2e7], damping=0.05)
    t = 0.01 * np.arange(n_t)

    def lazy_records(count):
        rng = da.random.default_rng(42)
        return rng.standard_normal((count, 3, n_t), chunks=(chunk, 3, n_t)) * 1e4

    say(f"## Dask: {records} records x 3 dof x {n_t} samples, generated lazily")
    say()
    with (
        worker_environment(),
        LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            memory_limit="4GiB",
        ) as cluster,
        Client(cluster) as client,
    ):
        forces = lazy_records(records)
        start = time.perf_counter()
        peaks = np.abs(sd.solve(system, t, forces, interpolation="foh").u).max(axis=-1).compute()
        elapsed = time.perf_counter() - start
        workers_rss = client.run(_rss_peak_mb)
    # the same records, solved here chunk by chunk (one chunk in memory at a time)
    start = time.perf_counter()
    local = np.concatenate(
        [
            np.abs(sd.solve(system, t, forces.blocks[i].compute(), interpolation="foh").u).max(
                axis=-1
            )
            for i in range(forces.numblocks[0])
        ]
    )
    local_time = time.perf_counter() - start
    agreement = float(np.abs(peaks - local).max() / np.abs(local).max())
    say("| run | time (s) | records/s |")
    say("|---|---|---|")
    say(
        f"| 2-worker LocalCluster (generate + solve + peaks) | {elapsed:.1f} | {records / elapsed:.0f} |"
    )
    say(
        f"| this process, chunk by chunk (generate + solve + peaks) | {local_time:.1f} | {records / local_time:.0f} |"
    )
    say()
    say(
        f"peaks equal to the local solve within {agreement:.1e}; peak RSS: client "
        f"{_rss_peak_mb():.0f} MiB, workers "
        + ", ".join(f"{v:.0f}" for v in workers_rss.values())
        + " MiB"
    )
    say()
    # records already on the workers; the numpy batch is timed in turn with the 2-worker run
    # (while its cluster is up and idle), so that both see the same phase of this machine
    f_local = lazy_records(on_workers).compute()

    def numpy_batch():
        sd.solve(system, t, f_local, interpolation="foh")

    timings = {}
    for workers in (1, 2):
        with (
            worker_environment(),
            LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
            ) as cluster,
            Client(cluster) as client,
        ):
            persisted = client.persist(lazy_records(on_workers))
            persisted.sum().compute()

            def run():
                sd.solve(system, t, persisted, interpolation="foh").u.sum().compute()

            if workers == 1:
                timings[workers] = median_time(run, repeats=3)
            else:
                timings[workers], numpy_time = paired_times(run, numpy_batch, repeats=5)
    say(f"{on_workers} records already on the workers (solve, u reduced on the workers):")
    say()
    say("| run | time (s) | records/s |")
    say("|---|---|---|")
    say(f"| numpy batch in one process | {numpy_time:.2f} | {on_workers / numpy_time:.0f} |")
    for workers, value in timings.items():
        say(f"| dask, {workers} worker(s) | {value:.2f} | {on_workers / value:.0f} |")
    say()
    return {
        "speedup": numpy_time / timings[2],
        "agreement": agreement,
        "worker_rss": max(workers_rss.values()),
    }


def _structure_cases_quietly(quick: bool):
    """`structure_cases` in a child process: its lines and results come back to the parent."""
    import contextlib
    import io

    LINES.clear()
    with contextlib.redirect_stdout(io.StringIO()):
        results = structure_cases(quick)
    return list(LINES), results


def structure_cases_fresh(quick: bool) -> dict:
    """Case 4 in a fresh process, like each size of case 1 (no state left by the others)."""
    context = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(1, mp_context=context) as pool:
        lines, results = pool.submit(_structure_cases_quietly, quick).result()
    for line in lines:
        say(line)
    return results


# ---------------------------------------------------------------------------------------
# Speed at finite-element sizes, on the first solve, in batches (issue 29)
# ---------------------------------------------------------------------------------------


def fe_chain(n_dof, sparse):
    """A fixed-free chain of n_dof masses (graded masses, Rayleigh damping), dense or CSR."""
    k = 1.0e4
    K = scipy.sparse.diags(
        [np.r_[np.full(n_dof - 1, 2 * k), k], np.full(n_dof - 1, -k), np.full(n_dof - 1, -k)],
        [0, 1, -1],
        format="csr",
    )
    M = scipy.sparse.diags(np.linspace(1.0, 2.0, n_dof), format="csr")
    C = 0.05 * M + 1.0e-4 * K
    if not sparse:
        M, C, K = M.toarray(), C.toarray(), K.toarray()
    return M, C, K


def modal_floor(f, shapes_loaded, shapes_out):
    """What any modal method does for u, v, a at the output rows: the rfft of the load rows,
    the modal force Phi_L^T f and the three real products Phi_out (q, q', q'') over the
    samples, and the irfft of the output rows of u and v."""
    n = f.shape[-1]
    spectrum = scipy.fft.rfft(f, axis=-1)
    q = shapes_loaded.T @ f
    for _ in range(3):
        shapes_out @ q
    rows = np.empty((2 * shapes_out.shape[0], spectrum.shape[-1]), dtype=complex)
    rows[:] = spectrum[:1]
    return scipy.fft.irfft(rows, n=n, axis=-1)


def best_paired(*runs, repeats=5):
    """The minimum of interleaved repeats (a, b, a, b, ...) after one warm-up each: on a
    shared machine the minimum is the least disturbed reading."""
    for run in runs:
        run()
    times = [[] for _ in runs]
    for _ in range(repeats):
        for run, store in zip(runs, times):
            start = time.perf_counter()
            run()
            store.append(time.perf_counter() - start)
    return [min(store) for store in times]


def fe_sizes_case(quick: bool) -> dict:
    """sam / modal floor for chains from 10 to 1000 dofs, dense and sparse, all modes and
    truncated, warm (plans kept)."""
    say("## Case 6: finite-element sizes, warm: sam (foh) / modal floor")
    say()
    say(
        "Fixed-free chains, Rayleigh damping. All modes: a random force on every dof; "
        "truncated (n_modes=50, static correction): a force on the tip dof; every dof "
        "returned. Floor: rfft of the load rows + Phi_L^T f + three real products "
        "Phi_out q (u, v, a) + irfft of the u and v output rows (numpy, BLAS threads as "
        "they come). Times: minimum of interleaved repeats."
    )
    say()
    say("| dofs | matrices | modes | N | sam (ms) | floor (ms) | sam / floor |")
    say("|---|---|---|---|---|---|---|")
    if quick:
        rows = [(10, False, None, 2**12), (100, False, None, 2**12), (300, True, 50, 2**12)]
    else:
        rows = [
            (n, sparse, modes, samples)
            for samples in (2**12, 2**14)
            for n, sparse, modes in (
                (10, False, None),
                (100, False, None),
                (100, True, None),
                (300, False, None),
                (300, True, 50),
                (1000, True, 50),
                (1000, False, 50),
                (1000, False, None),
            )
            if not (n == 1000 and modes is None and samples > 2**12)
        ]
    results = {}
    rng = np.random.default_rng(29)
    for n, sparse, modes, samples in rows:
        M, C, K = fe_chain(n, sparse)
        system = sd.System(M, C, K) if modes is None else sd.System(M, C, K, n_modes=modes)
        t = np.arange(samples) * 2e-3
        f = np.zeros((n, samples))
        if modes is None:
            f[:] = rng.standard_normal((n, samples))
            loaded = np.arange(n)
        else:
            f[-1] = rng.standard_normal(samples)
            loaded = np.array([n - 1])
        shapes = system.modes.shapes
        f_loaded = np.ascontiguousarray(f[loaded])
        sam, floor = best_paired(
            lambda: sd.solve(system, t, f),
            lambda: modal_floor(f_loaded, shapes[loaded], shapes),
            repeats=3 if n * samples >= 2**22 else 5,
        )
        kind = "sparse" if sparse else "dense"
        label = "all" if modes is None else str(modes)
        results[(n, kind, label, samples)] = sam / floor
        say(
            f"| {n} | {kind} | {label} | {samples} | {1e3 * sam:.1f} | {1e3 * floor:.1f} | "
            f"{sam / floor:.2f} |"
        )
    say()
    return results


def first_solve_case(quick: bool) -> dict:
    """A solve on a new System (modes, plans made) against a warm one, in turn."""
    say("## Case 7: the first solve on a new System / a warm solve, N = 4096")
    say()
    say(
        "Each repeat: a new System (its construction not timed), its first solve (modes "
        "and plans made), then a second solve on it (warm); minimum over the repeats."
    )
    say()
    say("| dofs | reading | first solve (ms) | warm (ms) | first / warm |")
    say("|---|---|---|---|---|")
    results = {}
    samples = 2**12
    t = np.arange(samples) * 2e-3
    for n in (3, 100):
        M, C, K = fe_chain(n, sparse=False)
        f = np.random.default_rng(n).standard_normal((n, samples))
        for reading in ("foh", "trig"):
            sd.solve(sd.System(M, C, K), t, f, interpolation=reading)  # imports, FFT plans
            first, warm = [], []
            for _ in range(3 if quick else 9):
                system = sd.System(M, C, K)
                start = time.perf_counter()
                sd.solve(system, t, f, interpolation=reading)
                middle = time.perf_counter()
                sd.solve(system, t, f, interpolation=reading)
                first.append(middle - start)
                warm.append(time.perf_counter() - middle)
            ratio = min(first) / min(warm)
            results[(n, reading)] = ratio
            say(
                f"| {n} | {reading} | {1e3 * min(first):.2f} | {1e3 * min(warm):.2f} | "
                f"{ratio:.2f} |"
            )
    say()
    return results


def batch_speed_case(quick: bool) -> dict:
    """A batch of 256 records (3 dofs) against a loop of single solves and the FFT floor."""
    batch, samples = (32, 2**12) if quick else (256, 2**14)
    say(f"## Case 8: a batch of {batch} records, 3 dofs, {samples} samples: batch / loop")
    say()
    system = paper.paper_system()
    t = np.arange(samples) * (paper.PERIOD / samples)
    forces = np.random.default_rng(8).standard_normal((batch, 3, samples))
    results = {}
    say(
        "| reading | batch (ms) | loop of singles (ms) | floor (ms) | loop / batch | batch / floor |"
    )
    say("|---|---|---|---|---|---|")
    for reading in ("foh", "trig"):
        whole, loop, floor = best_paired(
            lambda: sd.solve(system, t, forces, interpolation=reading),
            lambda: [sd.solve(system, t, x, interpolation=reading) for x in forces],
            lambda: fft_floor(forces),
            repeats=3,
        )
        results[reading] = (loop / whole, whole / floor)
        say(
            f"| {reading} | {1e3 * whole:.1f} | {1e3 * loop:.1f} | {1e3 * floor:.1f} | "
            f"{loop / whole:.2f} | {whole / floor:.2f} |"
        )
    say()
    return results


def non_classical_case(quick: bool) -> dict:
    """Non-classical / classical (3 dofs, trig and foh) and trig / FFT floor, warm."""
    say("## Case 9: non-classical / classical, 3 dofs, warm")
    say()
    P = np.array([[3.0, -2, 0], [-2, 3, -1], [0, -1, 3]])
    M3 = np.diag([10.0, 10, 5])
    classical = sd.System(M3, 40 * P, 1000 * P)
    non_classical = sd.System(M3, np.diag([40.0, 0, 0]) + 4 * P, 1000 * P)
    say(
        "| N | reading | classical (ms) | non-classical (ms) | non-classical / classical | classical / FFT floor |"
    )
    say("|---|---|---|---|---|---|")
    results = {}
    for samples in (2**12,) if quick else (2**12, 2**16):
        t = np.arange(samples) * (5 / samples)
        f = np.random.default_rng(0).standard_normal((3, samples))
        for reading in ("trig", "foh"):
            cl, nc, floor = best_paired(
                lambda: sd.solve(classical, t, f, interpolation=reading),
                lambda: sd.solve(non_classical, t, f, interpolation=reading),
                lambda: fft_floor(f),
                repeats=9,
            )
            results[(samples, reading)] = (nc / cl, cl / floor)
            say(
                f"| {samples} | {reading} | {1e3 * cl:.2f} | {1e3 * nc:.2f} | {nc / cl:.2f} | "
                f"{cl / floor:.2f} |"
            )
    say()
    return results


def speed_cases(quick: bool) -> str:
    """Cases 6-9 and their targets' line (the small cases first: the large models' plans
    and garbage would otherwise be what the first solves on 3 dofs time)."""
    first = first_solve_case(quick)
    non_classical = non_classical_case(quick)
    batch = batch_speed_case(quick)
    sizes = fe_sizes_case(quick)
    worst_size = max(sizes.values())
    worst_first = max(first.values())
    loop, floor = batch["foh"]
    nc = max(value[0] for value in non_classical.values())
    trig16 = [value[1] for key, value in non_classical.items() if key == (2**16, "trig")]
    lines = [
        f"sam / floor <= 3 at every size: worst {worst_size:.2f} ({yes(worst_size <= 3)})",
        f"first solve / warm <= 2: worst {worst_first:.2f} ({yes(worst_first <= 2)})",
        f"batch: loop / batch >= 1.3: {loop:.2f} ({yes(loop >= 1.3)}); batch / floor <= 2.5: "
        f"{floor:.2f} ({yes(floor <= 2.5)})",
        f"non-classical / classical <= 1.5: worst {nc:.2f} ({yes(nc <= 1.5)})",
    ]
    if trig16:
        lines.append(f"trig / floor <= 1.8 at 2^16: {trig16[0]:.2f} ({yes(trig16[0] <= 1.8)})")
    return "targets (issue 29): " + "; ".join(lines)


def yes(met: bool) -> str:
    return "yes" if met else "NO"


def only_case(name: str, quick: bool) -> str:
    """Run one case alone (``--only``) and return its targets' line."""
    if name == "dask":
        result = dask_case(quick)
        return (
            f"target: 2 workers / one process >= 1.2: {result['speedup']:.2f} "
            f"({yes(result['speedup'] >= 1.2)}); peaks vs local {result['agreement']:.1e} "
            f"(<= 1e-12: {yes(result['agreement'] <= 1e-12)}); worker RSS "
            f"{result['worker_rss']:.0f} MiB (< 1536: {yes(result['worker_rss'] < 1536)})"
        )
    if name == "speed":
        return speed_cases(quick)
    if name == "memory":
        memory = memory_case(quick)
        return "target: general path / viscous sam <= 10: " + ", ".join(
            f"{name} {memory[key]:.1f} ({yes(memory[key] <= 10)})"
            for name, key in (
                ("Maxwell as g", "general"),
                ("two branches in one g", "two branches"),
                ("fractional", "fractional"),
            )
        )
    spectra = spectrum_case(quick)
    ratio = spectra["ours"] / spectra["recursion"]
    return (
        f"target: spectrum time / samples-only recursion <= 1: {ratio:.2f} ({yes(ratio <= 1)}); "
        f"SD error {spectra['error']:.1e} (<= 1e-3: {yes(spectra['error'] <= 1e-3)})"
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes only")
    parser.add_argument("--out", type=Path, help="also write the output (Markdown) here")
    parser.add_argument(
        "--only",
        choices=["memory", "dask", "spectrum", "speed"],
        help="run one case only (with its target)",
    )
    args = parser.parse_args()
    say("# specdyn benchmarks")
    say()
    say(machine_line())
    say()
    if args.only:
        say(only_case(args.only, args.quick))
        if args.out:
            args.out.write_text("\n".join(LINES) + "\n")
        return 0
    if args.quick:
        paper_results = paper_cases([2**11, 2**12], slow_up_to=2**12)
        batch = batch_case(16, 1024)
        chain = chain_case(200, 20, 1024)
        structure = structure_cases_fresh(quick=True)
        spectra = spectrum_case(quick=True)
        memory = memory_case(quick=True)
    else:
        paper_results = paper_cases([2**k for k in range(11, 21)], slow_up_to=2**16)
        batch = batch_case(256, 4096)
        chain = chain_case(1000, 50, 4096)
        structure = structure_cases_fresh(quick=False)
        spectra = spectrum_case(quick=False)
        memory = memory_case(quick=False)
    speed = speed_cases(quick=args.quick)
    say("## Targets")
    say()
    n16 = 2**16 if 2**16 in paper_results else max(paper_results)
    n20 = 2**20 if 2**20 in paper_results else max(paper_results)
    r16 = paper_results[n16]
    r20 = paper_results[n20]
    checks = [
        (f"N = {n16}: lsim / sam trig >= 20", r16["lsim (foh)"][1], ">=", 20),
        (f"N = {n16}: lsim / sam foh >= 20", r16["lsim (foh)"][2], ">=", 20),
        (f"N = {n20}: sam (u, v, a) / FFT floor <= 2.0", r20["trig"] / r20["floor"], "<=", 2.0),
        (f"N = {n20}: sam peak traced memory / returned arrays <= 3", r20["memory"], "<=", 3.0),
        (
            "batch: sam / FFT floor of the same array <= 2.5",
            batch["trig"] / batch["floor"],
            "<=",
            2.5,
        ),
        ("chain: newmark (full) / sam (modes)", chain["newmark"] / chain["sam"], ">=", 1.0),
        ("warm sam trig / FFT floor, 3 dof <= 2.0", structure["warm"], "<=", 2.0),
        ("non-classical / classical warm sam <= 2", structure["non-classical"], "<=", 2.0),
        (
            "exact load, breakpoint in every interval: time (s) < 3",
            structure["exact time"],
            "<=",
            3.0,
        ),
        ("exact load: peak memory (MiB) < 300", structure["exact memory"], "<=", 300.0),
        ("statespace peak memory / output <= 4", structure["statespace memory"], "<=", 4.0),
        ("newmark sparse / bare sparse-LU loop <= 10", structure["newmark sparse"], "<=", 10.0),
        ("truncated model: dofs=[top] / all dofs <= 0.15", structure["rows"], "<=", 0.15),
        ("spectrum: SD error against exact peaks <= 1e-3", spectra["error"], "<=", 1e-3),
        (
            "spectrum: time / samples-only recursion <= 1",
            spectra["ours"] / spectra["recursion"],
            "<=",
            1.0,
        ),
        (
            "memory: general path (Maxwell as g) / viscous sam, 3 dof <= 10",
            memory["general"],
            "<=",
            10.0,
        ),
        (
            "memory: general path (two branches in one g) / viscous sam <= 10",
            memory["two branches"],
            "<=",
            10.0,
        ),
        ("memory: general path (fractional) / viscous sam <= 10", memory["fractional"], "<=", 10.0),
    ]
    say("| target | measured | met |")
    say("|---|---|---|")
    for name, value, sense, bound in checks:
        met = value >= bound if sense == ">=" else value <= bound
        say(f"| {name} | {value:.2f} | {'yes' if met else 'NO'} |")
    say()
    say(speed)
    if args.out:
        args.out.write_text("\n".join(LINES) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
