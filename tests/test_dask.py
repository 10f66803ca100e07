"""Batches on dask: lazy arrays, every scheduler, a LocalCluster and `specdyn batch` against
a scheduler and workers started as separate processes."""

import os
import pickle
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import dask
import dask.array as da
import numpy as np
import pytest
from distributed import Client, LocalCluster

import specdyn as sd
from specdyn import cli, io

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
M = np.diag([10.0, 10.0, 5.0])
PATTERN = np.array([[3.0, -2.0, 0.0], [-2.0, 3.0, -1.0], [0.0, -1.0, 3.0]])
C = 40.0 * PATTERN
C[0, 1] += 15.0  # non-classical: the first-order path
C[1, 0] += 15.0
K = 1000.0 * PATTERN


def batch(cases=60, n_t=512, seed=0):
    rng = np.random.default_rng(seed)
    t = 0.01 * np.arange(n_t)
    return t, rng.standard_normal((cases, 3, n_t)), rng.standard_normal((cases, 3)) * 0.01


@pytest.mark.parametrize("scheduler", ["threads", "processes", "sync"])
def test_dask_batch_equals_numpy_batch(scheduler):
    system = sd.System(M, C, K)
    t, f, u0 = batch()
    lazy = sd.solve(system, t, da.from_array(f, chunks=(16, 3, 512)), u0, interpolation="foh")
    assert isinstance(lazy.u, da.Array) and lazy.u.chunks[0] == (16, 16, 16, 12)
    eager = sd.solve(system, t, f, u0, interpolation="foh")
    u, v, a = dask.compute(lazy.u, lazy.v, lazy.a, scheduler=scheduler)
    for x, y in ((u, eager.u), (v, eager.v), (a, eager.a)):
        assert np.abs(x - y).max() <= 1e-12 * np.abs(y).max()


def test_dask_initial_conditions_dofs_and_bad_shapes():
    system = sd.System(M, C, K)
    t, f, u0 = batch(cases=20)
    forces = da.from_array(f, chunks=(5, 3, 512))
    lazy = sd.solve(system, t, forces, da.from_array(u0, chunks=(7, 3)), u0 * 3, dofs=[2])
    eager = sd.solve(system, t, f, u0, u0 * 3, dofs=[2])
    assert lazy.u.shape == (20, 1, 512)
    assert np.abs(lazy.u.compute() - eager.u).max() <= 1e-12 * np.abs(eager.u).max()
    with pytest.raises(ValueError, match="`force`"):
        sd.solve(system, t, forces[:, :2])
    with pytest.raises(ValueError, match="`u0`"):
        sd.solve(system, t, forces, np.zeros((19, 3)))


def test_dask_batch_broadcasts_one_initial_state_as_a_numpy_batch_does():
    system = sd.System(M, C, K)
    t, f, u0 = batch(cases=12)
    one_u0, one_v0 = u0[0], u0[1] * 5
    lazy = sd.solve(system, t, da.from_array(f, chunks=(5, 3, 512)), one_u0, one_v0)
    eager = sd.solve(system, t, f, one_u0, one_v0)
    alone = sd.solve(system, t, f[7], one_u0, one_v0)  # and each case as if solved alone
    for name in ("u", "v", "a"):
        computed = getattr(lazy, name).compute()
        np.testing.assert_allclose(computed, getattr(eager, name), rtol=0, atol=1e-12)
        np.testing.assert_allclose(computed[7], getattr(alone, name), rtol=0, atol=1e-12)


def lazy_solve_through(solve, system, t, forces):
    """`specdyn.lazy.solve_lazy` with the numpy entry point it calls per chunk given."""
    from specdyn.lazy import solve_lazy
    from specdyn.options import validated
    from specdyn.solve import METHODS

    options = validated("sam", METHODS["sam"].options, {})
    return solve_lazy(
        system, t, forces, None, None, method="sam", dofs=None, options=options, solve=solve
    )


def test_one_pass_per_chunk_for_u_v_and_a():
    calls = []

    def counting(*args, **kwargs):
        calls.append(1)
        return sd.solve(*args, **kwargs)

    system = sd.System(M, C, K)
    t, f, _ = batch(cases=40)
    lazy = lazy_solve_through(counting, system, t, da.from_array(f, chunks=(10, 3, 512)))
    peaks = dask.compute(
        *(abs(x).max(axis=-1) for x in (lazy.u, lazy.v, lazy.a)), scheduler="threads"
    )
    assert len(calls) == 4  # 4 chunks, each solved once for u, v and a
    assert peaks[0].shape == (40, 3)
    np.testing.assert_allclose(peaks[0], np.abs(sd.solve(system, t, f).u).max(axis=-1), rtol=1e-12)


@pytest.mark.blas_threads
def test_one_blas_thread_per_task_on_the_threaded_scheduler():
    threadpoolctl = pytest.importorskip("threadpoolctl")
    seen = []

    def recording(*args, **kwargs):
        pools = threadpoolctl.threadpool_info()
        seen.append([p["num_threads"] for p in pools if p["user_api"] == "blas"])
        return sd.solve(*args, **kwargs)

    system = sd.System(M, C, K)
    t, f, _ = batch(cases=40)
    lazy = lazy_solve_through(recording, system, t, da.from_array(f, chunks=(5, 3, 512)))
    lazy.u.sum().compute(scheduler="threads", num_workers=2)
    assert len(seen) == 8 and all(all(n == 1 for n in pools) for pools in seen)


@pytest.mark.blas_threads
def test_blas_limits_are_left_as_they_were():
    threadpoolctl = pytest.importorskip("threadpoolctl")
    before = [(p["internal_api"], p["num_threads"]) for p in threadpoolctl.threadpool_info()]
    system = sd.System(M, C, K)
    t, f, _ = batch(cases=40)
    sd.solve(system, t, da.from_array(f, chunks=(5, 3, 512))).u.compute(scheduler="threads")
    after = [(p["internal_api"], p["num_threads"]) for p in threadpoolctl.threadpool_info()]
    assert before == after


def test_system_pickles_small_after_solving():
    system = sd.System(M, C, K)
    t, f, _ = batch(cases=4)
    sd.solve(system, t, f)  # builds modes and plans
    size = len(pickle.dumps(system))
    assert size < 3 * (M.nbytes + C.nbytes + K.nbytes) + 2000
    copy = pickle.loads(pickle.dumps(system))
    assert copy.batch_key == system.batch_key if "batch_key" in system.__dict__ else True


@pytest.fixture(scope="module")
def cluster():
    """A scheduler in this process and two workers in processes of their own (started once
    for the tests of this module that need them: each costs a Python start)."""
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        yield cluster


def test_local_cluster_with_worker_processes(cluster):
    system = sd.System(M, C, K)
    t, f, u0 = batch(cases=64)
    eager = sd.solve(system, t, f, u0, interpolation="foh")
    with Client(cluster) as client:
        lazy = sd.solve(system, t, da.from_array(f, chunks=(8, 3, 512)), u0, interpolation="foh")
        peaks = np.abs(lazy.u).max(axis=-1).compute()
        u = lazy.u.compute()
        threads = client.run(
            lambda: [
                p["num_threads"]
                for p in __import__("threadpoolctl").threadpool_info()
                if p["user_api"] == "blas"
            ]
        )
    assert np.abs(u - eager.u).max() <= 1e-12 * np.abs(eager.u).max()
    assert np.allclose(peaks, np.abs(eager.u).max(axis=-1), rtol=1e-12, atol=0)
    # one BLAS thread per worker (one thread each)
    assert all(all(n == 1 for n in pools) for pools in threads.values())


# --- specdyn batch -----------------------------------------------------------------------


@pytest.fixture
def records(tmp_path):
    """A copy of the El Centro frame model and 40 records: El Centro scaled, some cut short
    (two grids), and one bad record."""
    for name in ("frame-elcentro.toml", "frame-K.mtx", "elcentro-ns.csv"):
        shutil.copy(EXAMPLES / name, tmp_path / name)
    t, ag = np.loadtxt(EXAMPLES / "elcentro-ns.csv", delimiter=",", skiprows=1, unpack=True)
    rng = np.random.default_rng(4)
    paths = []
    for i in range(40):
        n = 1559 if i % 4 else 900
        path = tmp_path / f"rec{i:02d}.csv"
        np.savetxt(
            path,
            np.column_stack([t[:n], ag[:n] * rng.uniform(0.5, 2.0)]),
            delimiter=",",
            header="t,ag",
            comments="",
            fmt="%.10g",
        )
        paths.append(path)
    return tmp_path, paths


def solve_one(folder, record):
    """The peaks that `specdyn solve` writes for one record (the model pointed at it)."""
    model = (folder / "frame-elcentro.toml").read_text()
    model = model.replace('ground = "elcentro-ns.csv"', f'ground = "{record.name}"')
    model = model.replace('file = "frame-elcentro.csv"', 'summary = "one-peaks.csv"')
    model = model.replace('plot = "frame-elcentro.png"\n', "")
    path = folder / "one.toml"
    path.write_text(model)
    assert cli.main(["solve", str(path), "--quiet"]) == 0
    rows = {}
    for line in (folder / "one-peaks.csv").read_text().splitlines()[1:]:
        quantity, dof, peak, _ = line.split(",")
        rows[(quantity, int(dof))] = float(peak)
    return rows


def read_peaks(path):
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    return header, {line.split(",")[0]: np.array(line.split(",")[1:], float) for line in lines[1:]}


def test_batch_in_threads_with_a_bad_record(records, capsys):
    folder, paths = records
    bad = folder / "bad.csv"
    bad.write_text("t,ag\n0,1\n0.02,nan\n")
    out = folder / "peaks.csv"
    code = cli.main(
        [
            "batch",
            str(folder / "frame-elcentro.toml"),
            *map(str, paths[:10]),
            str(bad),
            "--out",
            str(out),
            "--quiet",
        ]
    )
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "bad.csv" in err
    header, peaks = read_peaks(out)
    assert (
        header[0] == "record" and header[1:4] == ["u1", "u2", "u3"] and header[-1] == "base_shear"
    )
    assert list(peaks) == [str(p) for p in paths[:10]]  # the paths as given
    one = solve_one(folder, paths[3])
    for q in ("u", "v", "a", "a_abs"):
        for dof in (1, 2, 3):
            assert peaks[str(paths[3])][header.index(f"{q}{dof}") - 1] == pytest.approx(
                one[(q, dof)], rel=1e-9
            )
    assert peaks[str(paths[3])][-1] == pytest.approx(one[("base_shear", 0)], rel=1e-9)


def free_port():
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def check_batch_peaks(folder, paths, out):
    """The peaks file of `specdyn batch` on `paths`: a row a record, in order, each equal
    to the library's solve of that record, and one to what `specdyn solve` writes."""
    header, peaks = read_peaks(out)
    assert list(peaks) == [str(p) for p in paths]
    model = io.read_model(folder / "frame-elcentro.toml")
    for record in paths:
        t, force, ground = io.load_for_record(model, record)
        res = sd.solve(model.system, t, force, interpolation="foh")
        for dof in range(3):  # the peaks of the continuous response (exact between samples)
            assert peaks[str(record)][header.index(f"u{dof + 1}") - 1] == pytest.approx(
                res.peaks("u")[dof], rel=1e-9
            )
    one = solve_one(folder, paths[0])
    assert peaks[str(paths[0])][header.index("u3") - 1] == pytest.approx(one[("u", 3)], rel=1e-9)


def test_batch_against_a_scheduler_address_with_workers_in_other_processes(
    records, capsys, cluster
):
    folder, paths = records
    out = folder / "peaks.csv"
    args = ["batch", str(folder / "frame-elcentro.toml"), *map(str, paths)]
    code = cli.main(args + ["--scheduler", cluster.scheduler_address, "--out", str(out), "--quiet"])
    assert code == 0, capsys.readouterr().err
    check_batch_peaks(folder, paths, out)


@pytest.mark.slow  # three Python processes started: the `dask scheduler` and `dask worker` CLIs
def test_batch_against_a_scheduler_and_workers_in_other_processes(records, capsys):
    folder, paths = records
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask_cli = [sys.executable, "-m", "distributed.cli.dask_scheduler"]
    worker_cli = [sys.executable, "-m", "distributed.cli.dask_worker"]
    env = dict(os.environ)
    processes = [
        subprocess.Popen(
            dask_cli + ["--host", "127.0.0.1", "--port", str(port), "--dashboard-address", ":0"],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            env=env,
        )
    ]
    try:
        deadline = time.time() + 60
        while True:
            try:
                with socket.create_connection(("127.0.0.1", port), timeout=1):
                    break
            except OSError:
                if time.time() > deadline:
                    raise
                time.sleep(0.2)
        for _ in range(2):
            processes.append(
                subprocess.Popen(
                    worker_cli + [address, "--nthreads", "1", "--no-dashboard"],
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                    env=env,
                )
            )
        with Client(address, timeout=60) as client:
            client.wait_for_workers(2, timeout=60)
        out = folder / "peaks.csv"
        code = cli.main(
            [
                "batch",
                str(folder / "frame-elcentro.toml"),
                *map(str, paths),
                "--scheduler",
                address,
                "--out",
                str(out),
                "--quiet",
            ]
        )
        assert code == 0, capsys.readouterr().err
    finally:
        for process in processes[::-1]:
            process.terminate()
        for process in processes:
            process.wait(timeout=30)
    check_batch_peaks(folder, paths, out)


def test_batch_histories_in_zarr(records, capsys):
    zarr = pytest.importorskip("zarr")
    folder, paths = records
    out, store = folder / "peaks.csv", folder / "histories.zarr"
    args = ["batch", str(folder / "frame-elcentro.toml"), *map(str, paths[:5])]
    code = cli.main(args + ["--out", str(out), "--histories", str(store), "--quiet"])
    assert code == 0, capsys.readouterr().err
    model = io.read_model(folder / "frame-elcentro.toml")
    root = zarr.open_group(str(store), mode="r")
    for record in paths[:5]:
        t, force, ground = io.load_for_record(model, record)
        res = sd.solve(model.system, t, force, interpolation="foh")
        group = root[record.name]
        assert np.array_equal(group["t"][...], t)
        for q in "uva":
            stored = group[q][...]
            assert np.abs(stored - getattr(res, q)).max() <= 1e-12 * np.abs(getattr(res, q)).max()
        assert group["a_abs"].shape == (3, t.size)
    # an existing group is not overwritten
    code = cli.main(args + ["--out", str(out), "--histories", str(store)])
    assert code == 2 and "exists" in capsys.readouterr().err
