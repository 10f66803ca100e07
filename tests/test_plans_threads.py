"""Plans, threads and side effects: the SAM's cache, thread safety, and what stays behind."""

import concurrent.futures
import gc
import tracemalloc

import numpy as np
import pytest
import scipy.sparse
import threadpoolctl

import reference as ref
import specdyn as sd
from specdyn._plans import BUDGET, PlanBudget, PlanStore, plans_of

P = np.array([[3.0, -2, 0], [-2, 3, -1], [0, -1, 3]])
M3 = np.diag([10.0, 10, 5])


def mixed_cases():
    """(grid, interpolation, force, u0) cases on two grids and every reading."""
    rng = np.random.default_rng(0)
    cases = []
    for n in (256, 1000):
        t = np.arange(n) * (5 / n)
        for interpolation in ("trig", "zoh", "foh"):
            cases.append((t, interpolation, rng.standard_normal((3, n)), rng.standard_normal(3)))
        load = sd.PiecewiseLinear([0, 1.2, 1.2, 5], [[0, 0, 0, 0], [0, 0, 0, 0], [4, 4, 0, 0]])
        cases.append((t, "exact", load, rng.standard_normal(3)))
    return cases


@pytest.mark.blas_threads
@pytest.mark.parametrize("damping", ["classical", "non-classical"])
def test_one_system_shared_by_eight_threads(damping):
    C = 40 * P if damping == "classical" else np.diag([40.0, 0, 0]) + 4 * P
    cases = mixed_cases()
    alone = [
        sd.solve(sd.System(M3, C, 1000 * P), t, f, u0, interpolation=i) for t, i, f, u0 in cases
    ]
    shared = sd.System(M3, C, 1000 * P)
    before = threadpoolctl.threadpool_info()
    jobs = [k % len(cases) for k in range(160)]
    with concurrent.futures.ThreadPoolExecutor(max_workers=8) as pool:
        results = list(
            pool.map(
                lambda k: sd.solve(
                    shared, cases[k][0], cases[k][2], cases[k][3], interpolation=cases[k][1]
                ),
                jobs,
            )
        )
    for k, res in zip(jobs, results):
        scale = np.abs(alone[k].u).max()
        np.testing.assert_allclose(res.u, alone[k].u, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(res.v, alone[k].v, rtol=0, atol=1e-12 * np.abs(alone[k].v).max())
    assert threadpoolctl.threadpool_info() == before


@pytest.mark.blas_threads
def test_solving_leaves_the_thread_pools_as_they_were():
    before = threadpoolctl.threadpool_info()
    system = sd.System(M3, 40 * P, 1000 * P)
    for n in (64, 2**12, 2**17):
        t = np.arange(n) * 1e-3
        sd.solve(system, t, np.ones((3, n)))
    with threadpoolctl.threadpool_limits(limits=1):
        sd.solve(system, np.arange(64) * 1e-3, np.ones((3, 64)))
        inside = threadpoolctl.threadpool_info()
    assert threadpoolctl.threadpool_info() == before
    assert all(pool["num_threads"] == 1 for pool in inside), inside


def test_forget_releases_every_plan():
    system = sd.System(M3, 40 * P, 1000 * P)
    n = 2**18
    t = np.arange(n) * (5 / n)
    f = np.random.default_rng(0).standard_normal((3, n))
    gc.collect()
    tracemalloc.start()
    start = tracemalloc.get_traced_memory()[0]
    for interpolation in ("trig", "foh"):
        sd.solve(system, t, f, interpolation=interpolation)
    held = tracemalloc.get_traced_memory()[0] - start
    system.forget()
    gc.collect()
    after = tracemalloc.get_traced_memory()[0] - start
    tracemalloc.stop()
    assert held > 20 * 2**20  # the plans of two readings on a 2^18 grid were kept
    assert after < 8 * 2**20
    assert len(plans_of(system)) == 0


def test_plans_of_a_collected_system_are_released():
    """The plans live in the System's own store: nothing else refers to them but the
    budget's weak reference, so they go with the System, and the budget's account too."""
    import weakref

    system = sd.System(M3, 40 * P, 1000 * P)
    sd.solve(system, np.arange(512) * 0.01, np.ones((3, 512)))
    store = weakref.ref(plans_of(system))
    assert len(store()) > 0
    before = len(BUDGET)
    del system
    gc.collect()
    assert store() is None
    assert len(BUDGET) < before


def test_the_cache_is_bounded():
    cache_bytes = BUDGET.max_bytes
    systems = [sd.System(M3, (40 + k) * P, 1000 * P) for k in range(12)]
    t = np.arange(2**16) * 1e-4
    for system in systems:
        sd.solve(system, t, np.ones((3, t.size)))
    assert BUDGET.nbytes <= cache_bytes
    held = sum(plans_of(system).nbytes for system in systems)
    assert held <= cache_bytes  # the stores themselves, not only the account


def test_one_bound_across_stores_evicts_the_least_recently_used():
    budget = PlanBudget(max_bytes=3 * 800)
    first, second = PlanStore(budget), PlanStore(budget)
    made = []

    def plan(name):
        def build():
            made.append(name)
            return np.zeros(100)  # 800 bytes

        return build

    first.get("a", plan("a"))
    second.get("b", plan("b"))
    first.get("c", plan("c"))
    first.get("a", plan("a"))  # used again: b is now the oldest
    second.get("d", plan("d"))  # past the bound: b goes
    assert made == ["a", "b", "c", "d"]
    assert first.keys() == ["a", "c"] and second.keys() == ["d"]
    assert budget.nbytes == 3 * 800
    first.clear()
    assert budget.nbytes == 800 and len(first) == 0


def test_plans_are_read_only():
    from specdyn.sam import plans_for

    system = sd.System(M3, 40 * P, 1000 * P)
    grid, (_, second), _ = plans_for(system, 128, 0.01, "foh")
    for array in (grid.omega, grid.back, second.factors, second.multipliers, second.lam1):
        assert not array.flags.writeable


@pytest.mark.parametrize("method", ["sam", "modal", "statespace", "rk4", "rk45", "newmark"])
def test_one_info_schema_for_every_method(method):
    system = sd.System(M3, 40 * P, 1000 * P)
    t = np.arange(64) * 0.01
    res = sd.solve(system, t, np.ones((3, 64)), method=method, dofs=[2])
    assert {"method", "interpolation", "n_t", "dt", "dofs"} <= set(res.info)
    assert res.info["method"] == method and res.info["n_t"] == 64
    assert res.info["dt"] == pytest.approx(0.01)
    assert list(res.info["dofs"]) == [2]
    expected = {"sam": "foh", "modal": "foh", "statespace": "foh"}.get(method)  # one default
    assert res.info["interpolation"] == expected


def test_dofs_is_a_parameter_of_solve_not_an_option():
    from specdyn.solve import method_options

    assert all("dofs" not in method_options(m) for m in sd.METHODS)


def chain(n, k=1e4):
    K = scipy.sparse.diags(
        [np.full(n, 2 * k), np.full(n - 1, -k), np.full(n - 1, -k)], [0, 1, -1], format="csr"
    )
    M = scipy.sparse.identity(n, format="csr")
    return M, 0.01 * M + 1e-4 * K, K


def test_a_sparse_model_stays_sparse_for_newmark():
    # 300 dofs: the dense reference's System is the cost (1500 took 17 s of CPU)
    M, C, K = chain(300)
    system = sd.System(M, C, K)
    assert scipy.sparse.issparse(system.K)
    t = np.arange(200) * 1e-3
    f = np.zeros((300, 200))
    f[-1] = np.sin(30 * t)
    res = sd.solve(system, t, f, method="newmark")
    dense = sd.solve(sd.System(M.toarray(), C.toarray(), K.toarray()), t, f, method="newmark")
    np.testing.assert_allclose(res.u, dense.u, rtol=0, atol=1e-9 * np.abs(dense.u).max())


def test_a_small_sparse_model_solves_with_every_method():
    M, C, K = chain(12)
    system = sd.System(M, C, K)
    t = np.arange(128) * 1e-3
    f = np.random.default_rng(0).standard_normal((12, 128))
    exact = ref.lsim(M.toarray(), C.toarray(), K.toarray(), t, f, np.zeros(12), np.zeros(12))[0]
    for method in ("sam", "modal", "statespace"):
        res = sd.solve(system, t, f, method=method, interpolation="foh")
        np.testing.assert_allclose(res.u, exact, rtol=0, atol=1e-9 * np.abs(exact).max())


def test_a_large_sparse_model_is_not_made_dense():
    M, C, K = chain(5000)
    system = sd.System(M, C, K)
    with pytest.raises(
        ValueError, match=r"needs the dense matrices: 5000 x 5000 .*modes=k.*'newmark'"
    ):
        sd.solve(system, np.arange(16) * 1e-3, np.zeros((5000, 16)), method="sam")


def test_statespace_memory_is_bounded_by_its_output():
    n = 60
    K = (
        np.diag(np.full(n, 2e4))
        - np.diag(np.full(n - 1, 1e4), 1)
        - np.diag(np.full(n - 1, 1e4), -1)
    )
    system = sd.System(np.eye(n), np.diag(np.linspace(0, 3, n)), K)
    t = np.arange(3000) * 1e-3
    f = np.random.default_rng(0).standard_normal((n, 3000))
    sd.solve(system, t[:10], f[:, :10], method="statespace")  # the state matrices, once
    tracemalloc.start()
    res = sd.solve(system, t, f, method="statespace")
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak <= 4 * (res.u.nbytes + res.v.nbytes + res.a.nbytes)


def test_output_dofs_of_a_truncated_model_equal_the_rows_of_the_full_solve():
    M, C, K = chain(400, k=1e6)
    system = sd.System(M, 0.02 * M, K, modes=20)
    t = np.arange(512) * 1e-3
    f = np.random.default_rng(1).standard_normal((400, 512))
    full = sd.solve(system, t, f, interpolation="foh")
    top = sd.solve(system, t, f, dofs=[399, 17], interpolation="foh")
    for quantity in ("u", "v", "a"):
        whole, rows = getattr(full, quantity), getattr(top, quantity)
        np.testing.assert_allclose(rows, whole[[399, 17]], rtol=0, atol=1e-12 * np.abs(whole).max())
    # and the modal method (which transforms the physical force) agrees
    modal = sd.solve(system, t, f, method="modal", interpolation="foh")
    np.testing.assert_allclose(full.u, modal.u, rtol=0, atol=1e-9 * np.abs(modal.u).max())


def test_truncated_non_classical_model_loaded_on_every_dof():
    # more loaded dofs than kept modes: the SAM transforms the modal forces; reference: the
    # reduced model in its modal coordinates by statespace, plus the static correction
    # (K^-1 - Phi Omega^-2 Phi^T) f computed here with dense matrices
    M, _, K = chain(60, k=1e4)
    C = scipy.sparse.diags(np.r_[5.0, np.zeros(59)], format="csr")  # one damper: non-classical
    system = sd.System(M, C, K, modes=8)
    assert not system.is_classically_damped
    t = np.arange(256) * 2e-3
    f = np.random.default_rng(3).standard_normal((60, 256))
    res = sd.solve(system, t, f, interpolation="foh")
    phi, omega = system.modes.shapes, system.modes.omega
    reduced = sd.System(np.eye(8), phi.T @ C.toarray() @ phi, np.diag(omega**2))
    q = sd.solve(reduced, t, phi.T @ f, method="statespace", interpolation="foh")
    static = np.linalg.solve(K.toarray(), f) - phi @ ((phi.T @ f) / omega[:, None] ** 2)
    u = phi @ q.u + static
    np.testing.assert_allclose(res.u, u, rtol=0, atol=1e-9 * np.abs(u).max())
    np.testing.assert_allclose(res.v, phi @ q.v, rtol=0, atol=1e-9 * np.abs(q.v).max())


# --- the products of the hot paths (specdyn._blas): every branch against numpy ------------


@pytest.mark.parametrize(
    "rows, inner, columns",
    [(3, 3, 10), (6, 3, 40000), (6, 6, 33000), (1, 6, 5000), (80, 5, 801), (400, 3, 700)],
)
@pytest.mark.parametrize("kinds", ["real", "real on complex", "complex"])
@pytest.mark.parametrize("alpha, beta", [(1.0, 0.0), (1.0, 1.0), (-1.0, 1.0), (2.5, 0.5)])
def test_products_equal_numpy_on_every_branch(rows, inner, columns, kinds, alpha, beta):
    from specdyn._blas import gemm_into

    rng = np.random.default_rng(rows * columns)

    def draw(shape, complex_):
        x = rng.standard_normal(shape)
        return x + 1j * rng.standard_normal(shape) if complex_ else x

    weights = draw((rows, inner), kinds == "complex")
    x = draw((inner, columns), kinds != "real")
    start = draw((rows, columns), kinds != "real")
    out = start.copy()
    gemm_into(out, weights, x, alpha, beta)
    expected = beta * start + alpha * (weights @ x)
    np.testing.assert_allclose(out, expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())


def test_products_into_a_strided_output_equal_numpy():
    """An output that is not C-contiguous (a transposed view) gets the right values."""
    from specdyn._blas import gemm_into

    rng = np.random.default_rng(5)
    weights, x = rng.standard_normal((6, 3)), rng.standard_normal((3, 40000))
    start = rng.standard_normal((40000, 6))
    out = start.copy().T  # (6, 40000), Fortran order
    gemm_into(out, weights, x, 1.0, 1.0)
    np.testing.assert_allclose(out, start.T + weights @ x, rtol=1e-12, atol=1e-12)


def test_blocked_products_are_safe_under_threads():
    """Products cut into column blocks (each block's BLAS arguments are the call's own),
    from 8 threads at once: each equal to numpy's."""
    from specdyn._blas import matmul_new

    rng = np.random.default_rng(3)
    jobs = [
        (
            rng.standard_normal((6, 6)) + 1j * rng.standard_normal((6, 6)),
            rng.standard_normal((6, 20000)) + 1j * rng.standard_normal((6, 20000)),
        )
        for _ in range(32)
    ]
    with concurrent.futures.ThreadPoolExecutor(8) as pool:
        results = list(pool.map(lambda job: matmul_new(job[0], job[1], complex), jobs))
    for (weights, x), result in zip(jobs, results):
        np.testing.assert_allclose(result, weights @ x, rtol=1e-12, atol=1e-10)


def test_a_system_collected_while_a_store_is_locked_never_deadlocks():
    """The garbage collector may collect a System at any allocation, also inside a plan
    store's or the budget's locked section: nothing runs then (no finalizer takes a lock;
    a test run once hung on one), and the budget drops the dead store's account later."""
    t = np.linspace(0, 1, 64, endpoint=False)
    system = sd.System(M3, 40 * P, 1000 * P)
    sd.solve(system, t, np.ones((3, t.size)))
    store = plans_of(system)
    with store._lock, BUDGET._lock:  # as inside `get` and `charge`
        del system, store
        gc.collect()  # would hang here if collecting took either lock
    other = sd.System(M3, 41 * P, 1000 * P)
    sd.solve(other, t, np.ones((3, t.size)))
    assert len(plans_of(other)) > 0
