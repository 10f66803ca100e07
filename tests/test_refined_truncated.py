"""Peaks between samples of some rows of a truncated model (``n_modes=``, ``dofs=``): the
SAM keeps what it formed of the force (the modal forces and the static correction at the
rows, or the few loaded rows), not the force, and the problem is solved again on a finer
grid from that. Checked against the exact continuation of the same model solved for every
dof, against a 64 times sub-stepped solve by the modal method, and for independence from
the caller's array afterwards."""

import numpy as np
import pytest

import specdyn as sd
from specdyn._info import INFO_KEYS
from specdyn.loads import as_load
from specdyn.refined_peaks import ReducedForce
from specdyn.sam import solve_sam

N_DOF, KEPT, TOP = 8, 3, 7
ROWS = [TOP, 4]
#: Loaded on every dof (more than the modes: the modal forces are kept) or on two (the rows).
LOADED = {"every": list(range(N_DOF)), "few": [2, 5]}


def chain() -> sd.System:
    """An 8-dof chain with unequal masses and Rayleigh damping, its 3 lowest modes kept."""
    K = 1e4 * (2 * np.eye(N_DOF) - np.eye(N_DOF, k=1) - np.eye(N_DOF, k=-1))
    K[-1, -1] = 1e4
    M = np.diag(np.linspace(1.0, 2.0, N_DOF))
    return sd.System(M, 0.05 * M + 2e-4 * K, K, n_modes=KEPT)


def record(loaded: str, seed: int = 0):
    """(t, f): smooth forces of different amplitudes and phases on the `loaded` dofs."""
    t = np.arange(250) * 0.01
    rng = np.random.default_rng(seed)
    f = np.zeros((N_DOF, t.size))
    for dof in LOADED[loaded]:
        amplitude, phase, rate = rng.uniform(50.0, 150.0), rng.uniform(0, np.pi), rng.uniform(6, 20)
        f[dof] = amplitude * np.sin(rate * t + phase) * np.exp(-0.8 * t)
    return t, f


def sub_stepped(system, t, f, reading, factor=64):
    """u of the same problem on a grid `factor` times finer, the force read there as
    `reading` reads it (the same function), by the modal method: (fine t, u)."""
    fine = t[0] + (t[1] - t[0]) / factor * np.arange((t.size - 1) * factor + 1)
    if reading == "foh":
        force = np.stack([np.interp(fine, t, row) for row in f])
    else:
        force = f[:, np.minimum(np.arange(fine.size) // factor, t.size - 1)]
    res = sd.solve(system, fine, force, method="modal", interpolation=reading)
    return fine, np.asarray(res.u)


@pytest.mark.parametrize("loaded", sorted(LOADED))
@pytest.mark.parametrize("reading", ["foh", "zoh"])
def test_rows_have_the_peaks_of_the_every_dof_continuation(loaded, reading):
    system = chain()
    t, f = record(loaded)
    some = sd.solve(system, t, f, dofs=ROWS, interpolation=reading)
    every = sd.solve(system, t, f, interpolation=reading)
    assert isinstance(some.between.load, ReducedForce)
    for quantity, rtol in (("u", 1e-8), ("v", 1e-8), ("a", 1e-7)):
        np.testing.assert_allclose(
            some.peaks(quantity), every.peaks(quantity)[ROWS], rtol=rtol, err_msg=quantity
        )
        np.testing.assert_allclose(
            some.peak_times(quantity), every.peak_times(quantity)[ROWS], atol=0.01 / 50
        )
    # the coarse samples miss the peaks, so the search did something
    assert np.max(some.peaks("v") / some.peaks("v", samples_only=True)) > 1.0001


@pytest.mark.parametrize("loaded", sorted(LOADED))
@pytest.mark.parametrize("reading", ["foh", "zoh"])
def test_rows_peaks_bound_a_sub_stepped_solve(loaded, reading):
    """The peak of u is at least the largest of 64 times finer samples, and above it by no
    more than a smooth maximum can rise between them, (w h)^2 / 8 of it."""
    system = chain()
    t, f = record(loaded, seed=3)
    peaks = sd.solve(system, t, f, dofs=ROWS, interpolation=reading).peaks("u")
    fine, u = sub_stepped(system, t, f, reading)
    largest = np.abs(u[ROWS]).max(axis=1)
    h = fine[1] - fine[0]
    rise = (system.natural_frequencies.max() * h) ** 2 / 8
    assert np.all(peaks >= largest * (1 - 1e-10))
    assert np.all(peaks <= largest * (1 + rise))


@pytest.mark.parametrize("loaded", sorted(LOADED))
@pytest.mark.parametrize("reading", ["foh", "zoh"])
def test_a_batch_and_its_cases(loaded, reading):
    system = chain()
    t, f = record(loaded, seed=1)
    _, g = record(loaded, seed=2)
    batch = np.stack([f, g])
    some = sd.solve(system, t, batch, dofs=[TOP], interpolation=reading)
    every = sd.solve(system, t, batch, interpolation=reading)
    for quantity, rtol in (("u", 1e-8), ("a", 1e-7)):
        np.testing.assert_allclose(
            some.peaks(quantity), every.peaks(quantity)[:, [TOP]], rtol=rtol, err_msg=quantity
        )
    alone = sd.solve(system, t, g, dofs=[TOP], interpolation=reading)
    np.testing.assert_allclose(some.case(1).peaks("u"), alone.peaks("u"), rtol=1e-12)


@pytest.mark.parametrize("loaded", sorted(LOADED))
@pytest.mark.parametrize("reading", ["foh", "zoh"])
def test_peaks_do_not_depend_on_the_callers_array_afterwards(loaded, reading):
    system = chain()
    t, f = record(loaded, seed=4)
    for force in (f, np.stack([f, 0.5 * f])):
        mine = force.copy()
        res = sd.solve(system, t, mine, dofs=[TOP], interpolation=reading)
        mine[:] = np.random.default_rng(0).normal(size=mine.shape)
        again = sd.solve(system, t, force.tolist(), dofs=[TOP], interpolation=reading)
        for quantity in ("u", "a"):
            np.testing.assert_allclose(res.peaks(quantity), again.peaks(quantity), rtol=1e-12)


@pytest.mark.parametrize("loaded", sorted(LOADED))
def test_the_kept_force_is_small_and_private(loaded):
    """No array of n_dof x n_t is kept (the modal forces, or the few loaded rows, and the
    static correction at the row), none a view of the caller's, none in `info`."""
    system = chain()
    t, f = record(loaded)
    for force in (f, np.stack([f, f[::-1]])):
        res = sd.solve(system, t, force, dofs=[TOP], interpolation="foh")
        kept = res.between.load
        assert isinstance(kept, ReducedForce)
        arrays = [kept.basis, kept.coefficients] + ([] if kept.static is None else [kept.static])
        for array in arrays:
            assert array.size < N_DOF * t.size
            assert not array.flags.writeable
            assert not np.may_share_memory(array, force)
        assert kept.coefficients.shape[-2] <= KEPT
        assert (kept.static is None) == (loaded == "few")
        assert set(res.info) == set(INFO_KEYS)


def test_other_methods_and_readings_keep_the_force_as_before():
    """'modal' hands nothing over: it keeps a copy (the same peaks); every dof, or the
    'trig' reading, keeps no `ReducedForce` either."""
    system = chain()
    t, f = record("every")
    modal = sd.solve(system, t, f, dofs=ROWS, method="modal", interpolation="foh")
    assert isinstance(modal.between.load, np.ndarray)
    sam = sd.solve(system, t, f, dofs=ROWS, interpolation="foh")
    np.testing.assert_allclose(modal.peaks("u"), sam.peaks("u"), rtol=1e-8)
    for res in (sd.solve(system, t, f), sd.solve(system, t, f, dofs=ROWS, interpolation="trig")):
        assert not isinstance(getattr(res.between, "load", None), ReducedForce)


def test_a_solvers_own_response_is_not_continued():
    """`solve_sam` called directly (not through `specdyn.solve`) hands the kept force over
    in `between`; its peaks between samples are refused as for any response made by hand."""
    system = chain()
    t, f = record("every")
    load = as_load(f, N_DOF, t)
    zero = np.zeros(N_DOF)
    res = solve_sam(system, t, t[1] - t[0], load, zero, zero, dofs=[TOP], interpolation="foh")
    with pytest.raises(ValueError, match="carries no system and load"):
        res.peaks("u")
    np.testing.assert_allclose(res.peaks("u", samples_only=True), np.abs(res.u).max(axis=1))


def test_a_batch_solved_in_chunks_loaded_differently():
    """A batch in two chunks (`CHUNK_BYTES`), the first loaded on few dofs (no modal forces
    formed), the second on every dof: the cases' peaks are those of each solved alone."""
    from specdyn.sam.solver import CHUNK_BYTES

    system = chain()
    t, few = record("few", seed=5)
    _, every = record("every", seed=6)
    chunk = CHUNK_BYTES // (16 * N_DOF * t.size)
    batch = np.stack([few] * chunk + [every])
    res = sd.solve(system, t, batch, dofs=[TOP], interpolation="foh")
    assert res.between.load.coefficients.shape == (chunk + 1, KEPT, t.size)
    for index, force in ((0, few), (chunk, every)):
        alone = sd.solve(system, t, force, dofs=[TOP], interpolation="foh")
        exact = sd.solve(system, t, force, interpolation="foh").peaks("u")[[TOP]]
        np.testing.assert_allclose(res.case(index).peaks("u"), alone.peaks("u"), rtol=1e-12)
        np.testing.assert_allclose(res.case(index).peaks("u"), exact, rtol=1e-8)
