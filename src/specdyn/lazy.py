"""Batches as lazy dask arrays: thousands to millions of load cases on any dask scheduler.

`specdyn.solve` hands a ``dask.array`` force (batch, n_dof, n_t), chunked along the batch,
to `solve_lazy`: every chunk is one task that solves its cases with the numpy solver in one
vectorised pass and returns u, v and a together (stacked), so that the three quantities of a
chunk come from one pass. Nothing is computed until the caller reduces or stores the arrays.

The System travels with the graph (it pickles its matrices only, `System.__getstate__`);
a worker keeps the first copy it receives of each System (`resident`), so that every task
on that worker finds the SAM's plans already built. While a task runs, BLAS runs one thread
(`one_blas_thread`: counted over the running tasks and lifted when the last one ends, so
nothing is left behind); dask's worker processes start with one BLAS thread anyway, and the
SAM's FFTs use one thread.
"""

from __future__ import annotations

import functools
import threading
from collections import OrderedDict

import numpy as np

from specdyn.system import System

#: A worker keeps at most this many Systems (each with its plans in the plan cache).
RESIDENT_SYSTEMS = 16

_resident: OrderedDict[str, System] = OrderedDict()
_resident_lock = threading.Lock()


#: The environment that dask worker processes started by specdyn get (`worker_environment`):
#: glibc keeps freed memory for reuse instead of returning every large block to the system
#: (dask's default, MALLOC_TRIM_THRESHOLD_=65536, makes each of the SAM's large temporaries
#: fresh pages: the solves ran 1.7x slower in a worker than in a plain process).
WORKER_ENVIRONMENT = {"MALLOC_TRIM_THRESHOLD_": 2**30, "MALLOC_MMAP_THRESHOLD_": 2**30}


def worker_environment():
    """A `dask.config.set` context for creating a LocalCluster whose workers get
    `WORKER_ENVIRONMENT` (scoped: the configuration is restored on exit). The same keys
    suit a cluster of one's own: ``distributed.nanny.pre-spawn-environ``.

    Returns
    -------
    context manager
        The `dask.config.set` context; a cluster made inside it starts its workers with
        the environment.

    Examples
    --------
    >>> import dask
    >>> from specdyn.lazy import worker_environment
    >>> with worker_environment():  # e.g. distributed.LocalCluster(n_workers=2) here
    ...     print(dask.config.get("distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_"))
    1073741824
    """
    import dask

    return dask.config.set(
        {f"distributed.nanny.pre-spawn-environ.{k}": v for k, v in WORKER_ENVIRONMENT.items()}
    )


def is_dask_array(value: object) -> bool:
    """Whether `value` is a dask array (without importing dask)."""
    return type(value).__module__.split(".")[0] == "dask" and hasattr(value, "chunks")


def batch_key(system: System) -> str:
    """The name that `system` and its pickled copies share (made with the System)."""
    return system.__dict__["batch_key"]


def resident(system: System) -> System:
    """The first copy of `system` that this process received (same `batch_key`), so that
    all tasks share one System and its plans."""
    key = batch_key(system)
    with _resident_lock:
        kept = _resident.get(key)
        if kept is not None:
            _resident.move_to_end(key)
            return kept
        _resident[key] = system
        while len(_resident) > RESIDENT_SYSTEMS:
            _resident.popitem(last=False)
        return system


class _OneBlasThread:
    """One BLAS thread while any task of this process runs, the previous counts back when
    the last one ends: a count under a lock, so that concurrent tasks of a threaded scheduler
    do not undo each other's limit. OpenBLAS (without OpenMP) takes a limit only from its
    "controlling thread" (threadpoolctl), so each change first hands control to the thread
    that makes it, and control is released after; nothing is left behind."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._users = 0
        self._saved: list = []

    def __enter__(self):
        with self._lock:
            if self._users == 0:
                self._saved = [(lib, lib.get_num_threads()) for lib in _blas_libraries()]
                _set_threads([(lib, 1) for lib, _ in self._saved])
            self._users += 1
        return self

    def __exit__(self, *exc) -> None:
        with self._lock:
            self._users -= 1
            if self._users == 0:
                _set_threads(self._saved)
                self._saved = []


@functools.cache
def _blas_libraries():
    """The BLAS libraries loaded (numpy's and scipy's load with them): found once."""
    try:
        from threadpoolctl import ThreadpoolController
    except ImportError:  # pragma: no cover - threadpoolctl comes with specdyn[dask]
        return ()
    return tuple(ThreadpoolController().select(user_api="blas").lib_controllers)


def _set_threads(pairs) -> None:
    for lib, count in pairs:
        release = getattr(type(lib), "clear_controlling_thread", None)
        if release is not None:
            release(force=True)
        lib.set_num_threads(count)
        if release is not None:
            release(force=True)


#: The process's BLAS limit for dask tasks (see `_OneBlasThread`).
one_blas_thread = _OneBlasThread()


def _solve_chunk(system, t, force, u0, v0, method, dofs, options, solve):
    """u, v, a of one chunk of cases, stacked: (3, cases, n_out, n_t), with one BLAS thread
    per task thread (`solve`: the numpy entry point, passed in so that this module does not
    import the one that imports it)."""
    with one_blas_thread:
        response = solve(
            resident(system), t, np.asarray(force), u0, v0, method=method, dofs=dofs, **options
        )
    return np.stack([response.u, response.v, response.a])


def _vectors(value, name, batch, n_dof, chunks):
    """u0 or v0 of a dask batch as a dask array (batch, n_dof) with the force's chunks."""
    import dask.array as da

    if value is None:
        return da.zeros((batch, n_dof), chunks=(chunks, n_dof))
    if is_dask_array(value):
        array = value
    else:
        from specdyn import _validation as check

        array = check.as_finite_array(value, name)
        if array.ndim == 0 and n_dof == 1:
            array = array.reshape(1)
        if array.shape == (n_dof,):  # one initial state for every case, as a numpy batch
            array = np.broadcast_to(array, (batch, n_dof))
    if array.shape != (batch, n_dof):
        raise ValueError(
            f"`{name}` has shape {array.shape}; expected ({n_dof},) or ({batch}, {n_dof}) "
            f"for a batch of {batch} cases"
        )
    if not is_dask_array(array):
        return da.from_array(array, chunks=(chunks, n_dof))
    return array.rechunk((chunks, n_dof))


def solve_lazy(system: System, t, force, u0, v0, *, method, dofs, options, solve):
    """The response of a dask batch `force` (batch, n_dof, n_t): u, v, a lazy dask arrays
    (batch, n_out, n_t) with the force's chunks along the batch (see the module); each
    chunk solved by `solve` (`specdyn.solve.solve`) on its numpy cases."""
    import dask.array as da

    from specdyn import _validation as check
    from specdyn.response import Response

    times, dt = check.time_grid(t)
    n = system.n_dof
    if force.ndim != 3 or force.shape[1:] != (n, times.size):
        raise ValueError(
            f"`force` (a dask array) has shape {force.shape}; expected (batch, {n}, "
            f"{times.size}) from `system` ({n} dof) and `t` ({times.size},)"
        )
    if not np.issubdtype(force.dtype, np.floating) and not np.issubdtype(force.dtype, np.integer):
        raise ValueError(f"`force` must hold real numbers; got dtype {force.dtype}")
    rows = check.output_dofs(dofs, n)
    n_out = n if rows is None else len(rows)
    force = force.rechunk({1: -1, 2: -1})
    chunks = force.chunks[0]
    batch = force.shape[0]
    initial_u = _vectors(u0, "u0", batch, n, chunks)
    initial_v = _vectors(v0, "v0", batch, n, chunks)
    stacked = da.blockwise(
        _solve_chunk,
        "qbkt",
        system,
        None,
        times,
        None,
        force.astype(float),
        "bit",
        initial_u,
        "bi",
        initial_v,
        "bi",
        method,
        None,
        rows,
        None,
        options,
        None,
        solve,
        None,
        new_axes={"q": 3, "k": n_out},
        concatenate=True,
        dtype=float,
        meta=np.empty((0, 0, 0, 0)),
    )
    info = {
        "method": method,
        # samples: the one default reading of every method that takes a reading
        "interpolation": options.get("interpolation")
        or ("foh" if "interpolation" in options else None),
        "n_t": times.size,
        "dt": dt,
        "dofs": np.arange(n) if rows is None else rows,
        "lazy": True,
        "chunks": chunks,
    }
    return Response(times, stacked[0], stacked[1], stacked[2], method, info)
