"""Twin tests of the SAM's fast paths against the plain formulas they replace (issue 29).

Each fast path (closed-form hold coefficients, real products on real views, transients
added in the modal domain, the projection after the inverse transform, the static
correction by its columns, the acceleration from the modal equation of motion) is checked
against the direct, readable computation written out here, or against an independent
reference (mpmath's matrix exponential, the state-space solution).
"""

import mpmath
import numpy as np
import pytest
import scipy.linalg
import scipy.sparse
from hypothesis import given
from hypothesis import strategies as st

import specdyn as sd
from specdyn._exact import oscillator_holds
from specdyn.sam import solver
from specdyn.sam.spectrum import add_transients, project_real


def augmented_reference(omega, c, h, dps=40):
    """Gamma0, Gamma1 from mpmath's exponential of the augmented matrix (Van Loan)."""
    with mpmath.workdps(dps):
        A = mpmath.matrix(
            [[0, h, 0, 0], [-omega * omega * h, -c * h, h, 0], [0, 0, 0, 1], [0, 0, 0, 0]]
        )
        E = mpmath.expm(A)
        return (
            np.array([float(E[0, 2]), float(E[1, 2])]),
            np.array([float(E[0, 3]), float(E[1, 3])]),
        )


def natural_scales(omega, c, h):
    """The size the u and v entries of Gamma take (h^2, 1/omega^2, h/c for u)."""
    inf = np.inf
    su = min(h * h, 1 / omega**2 if omega else inf, h / c if c else inf)
    sv = min(h, 1 / omega if omega else inf, 1 / c if c else inf)
    return np.array([su, sv])


def holds_error(omega, c, h):
    g0, g1 = oscillator_holds(np.array([omega]), np.array([c]), h)
    r0, r1 = augmented_reference(omega, c, h)
    scale = natural_scales(omega, c, h)
    return max(
        float(np.max(np.abs(g0[0] - r0) / np.maximum(np.abs(r0), scale))),
        float(np.max(np.abs(g1[0] - r1) / np.maximum(np.abs(r1), scale))),
    )


def tolerance(omega, h):
    # the phase omega h carries the input's own rounding: 1e-13, and eps times omega h
    return max(1e-13, 1e-16 * omega * h)


EDGES = [
    (0.0, 0.0),  # rigid, free
    (0.0, 3.0),  # rigid, damped
    (1e-8, 0.0),
    (1.0, 0.0),  # undamped
    (2 * np.pi, 0.0),  # a full period in the step
    (10.0, 2 * 10.0),  # critical
    (10.0, 2 * 10.0 * (1 - 1e-9)),  # just under critical
    (10.0, 2 * 10.0 * (1 + 1e-9)),  # just over critical
    (10.0, 2 * 10.0 * 3.0),  # over-damped
    (10.0, 2 * 10.0 * 100.0),  # heavily over-damped: a slow and a very fast value
    (1e3, 2 * 1e3 * 0.02),  # omega h large
    (1e4, 2 * 1e4 * 1.0),  # critical, omega h large
]


@pytest.mark.parametrize("h", [1e-3, 0.05, 1.0])
@pytest.mark.parametrize("omega, c", EDGES)
def test_closed_form_holds_against_mpmath_at_the_edges(omega, c, h):
    assert holds_error(omega, c, h) <= tolerance(omega, h)


@given(
    log_omega=st.floats(-4, 4),
    log_zeta=st.floats(-4, 2.5),
    log_h=st.floats(-4, 0),
    zero=st.sampled_from(["", "omega", "c"]),
)
def test_closed_form_holds_against_mpmath(log_omega, log_zeta, log_h, zero):
    omega, h = 10.0**log_omega, 10.0**log_h
    c = 2 * omega * 10.0**log_zeta
    if zero == "omega":
        omega, c = 0.0, 10.0**log_zeta
    elif zero == "c":
        c = 0.0
    assert holds_error(omega, c, h) <= tolerance(omega, h)


def test_closed_form_holds_against_scipy_expm_where_it_is_well_conditioned():
    rng = np.random.default_rng(3)
    omega = 10 ** rng.uniform(-2, 1.5, 60)
    c = 2 * omega * rng.choice([0.0, 0.02, 1.0, 1 - 1e-8, 3.0], 60)
    h = 0.01
    g0, g1 = oscillator_holds(omega, c, h)
    for k in range(omega.size):
        A = np.array([[0, h, 0, 0], [-(omega[k] ** 2) * h, -c[k] * h, h, 0], [0, 0, 0, 1], [0] * 4])
        E = scipy.linalg.expm(A)
        scale = natural_scales(omega[k], c[k], h)
        assert np.all(np.abs(g0[k] - E[:2, 2]) <= 1e-13 * np.maximum(np.abs(E[:2, 2]), scale))
        assert np.all(np.abs(g1[k] - E[:2, 3]) <= 1e-13 * np.maximum(np.abs(E[:2, 3]), scale))


def test_negative_damping_goes_through_the_exponential():
    g0, g1 = oscillator_holds(np.array([3.0]), np.array([-0.5]), 0.1)
    r0, r1 = augmented_reference(3.0, -0.5, 0.1)
    np.testing.assert_allclose(g0[0], r0, rtol=1e-13)
    np.testing.assert_allclose(g1[0], r1, rtol=1e-13)


@given(
    n_out=st.integers(1, 7),
    m=st.integers(1, 7),
    batch=st.integers(1, 3),
    bins=st.integers(1, 40),
    seed=st.integers(0, 2**16),
)
def test_real_projection_is_the_complex_product(n_out, m, batch, bins, seed):
    rng = np.random.default_rng(seed)
    rows = rng.standard_normal((n_out, m))
    modal = rng.standard_normal((2, m, batch, bins)) + 1j * rng.standard_normal((2, m, batch, bins))
    plain = np.einsum("ok,qkbn->qobn", rows.astype(complex), modal)
    fast = project_real(rows, modal.copy())
    np.testing.assert_allclose(fast, plain, rtol=1e-13, atol=1e-13 * np.abs(plain).max())


def test_real_projection_of_a_strided_stack():
    # the modal spectra of one quantity taken from a larger stack (not contiguous)
    rng = np.random.default_rng(1)
    rows = rng.standard_normal((3, 5))
    modal = rng.standard_normal((2, 5, 2, 900)) + 1j * rng.standard_normal((2, 5, 2, 900))
    plain = np.einsum("ok,qkbn->qobn", rows.astype(complex), modal[:, :, 1:])
    fast = project_real(rows, modal[:, :, 1:])
    np.testing.assert_allclose(fast, plain, rtol=1e-13, atol=1e-13 * np.abs(plain).max())


@given(
    m=st.integers(1, 6),
    batch=st.integers(1, 6),
    bins=st.integers(1, 20000),
    seed=st.integers(0, 2**16),
)
def test_transients_added_mode_by_mode(m, batch, bins, seed):
    rng = np.random.default_rng(seed)
    modal = rng.standard_normal((m, batch, bins)) + 1j * rng.standard_normal((m, batch, bins))
    coefficients = rng.standard_normal((batch, 2, m)) + 1j * rng.standard_normal((batch, 2, m))
    inverse = rng.standard_normal((m, bins)) + 1j * rng.standard_normal((m, bins))
    back = np.exp(-1j * rng.uniform(0, np.pi, bins))
    # the two factors 1/den and w/den written out
    factors = np.stack([inverse, inverse * back])
    plain = modal + np.einsum("bjk,jkn->kbn", coefficients, factors)
    add_transients(modal, coefficients, inverse, back)
    np.testing.assert_allclose(modal, plain, rtol=1e-13, atol=1e-13 * np.abs(plain).max())


def chain(n, sparse=False):
    K = scipy.sparse.diags(
        [np.r_[np.full(n - 1, 2e4), 1e4], np.full(n - 1, -1e4), np.full(n - 1, -1e4)],
        [0, 1, -1],
        format="csr",
    )
    M = scipy.sparse.diags(np.linspace(1.0, 2.0, n), format="csr")
    C = 0.05 * M + 1e-4 * K
    if not sparse:
        M, C, K = M.toarray(), C.toarray(), K.toarray()
    return M, C, K


@pytest.mark.parametrize("interpolation", ["foh", "zoh", "trig"])
def test_modal_acceleration_against_the_state_space_solution(interpolation):
    # 64 dofs: from MODAL_ACCELERATION_DOFS on, a comes from the modal equation of motion
    n = 64
    assert n >= solver.MODAL_ACCELERATION_DOFS
    M, C, K = chain(n)
    system = sd.System(M, C, K)
    rng = np.random.default_rng(0)
    t = np.arange(256) * 2e-3
    f = rng.standard_normal((n, t.size))
    u0, v0 = 1e-3 * rng.standard_normal(n), rng.standard_normal(n)
    sam = sd.solve(system, t, f, u0, v0, interpolation=interpolation)
    # the physical equation of motion at the samples, written out, from the same u and v
    a_plain = np.linalg.solve(M, f - C @ sam.v - K @ sam.u)
    np.testing.assert_allclose(sam.a, a_plain, rtol=0, atol=1e-11 * np.abs(a_plain).max())
    if interpolation != "trig":
        reference = sd.solve(system, t, f, u0, v0, method="statespace", interpolation=interpolation)
        for name in "uva":
            x, y = getattr(sam, name), getattr(reference, name)
            np.testing.assert_allclose(x, y, rtol=0, atol=1e-10 * np.abs(y).max())


def truncated_pair(n=40, modes=6):
    M, C, K = chain(n, sparse=True)
    return sd.System(M, C, K, n_modes=modes), M, C, K


@pytest.mark.parametrize("loaded", [[39], [0, 20, 39]])
def test_static_correction_by_columns_is_the_correction(loaded):
    system, *_ = truncated_pair()
    rng = np.random.default_rng(2)
    f = np.zeros((2, 40, 300))
    f[:, loaded] = rng.standard_normal((2, len(loaded), 300))
    out = np.array([3, 39])
    fast = solver._static_correction(system, f, out)
    plain = system.static_correction(f, out)
    np.testing.assert_allclose(fast, plain, rtol=0, atol=1e-13 * np.abs(plain).max())
    everything = solver._static_correction(system, f, np.arange(40))
    np.testing.assert_allclose(
        everything, system.static_correction(f), rtol=0, atol=1e-13 * np.abs(plain).max()
    )


@pytest.mark.parametrize("interpolation", ["foh", "trig"])
def test_truncated_model_all_dofs_by_the_time_domain_projection(interpolation):
    # 40 dofs out of 6 modes: the modal spectra are transformed and mapped after; every
    # row must equal the same solve asked for that row alone (mapped in the spectra)
    system, *_ = truncated_pair()
    rng = np.random.default_rng(4)
    t = np.arange(512) * 2e-3
    f = np.zeros((40, t.size))
    f[-1] = rng.standard_normal(t.size)
    u0 = 1e-4 * rng.standard_normal(40)
    every = sd.solve(system, t, f, u0, interpolation=interpolation)
    for row in (0, 17, 39):
        alone = sd.solve(system, t, f, u0, interpolation=interpolation, dofs=[row])
        for name in "uva":
            x, y = getattr(every, name)[row], getattr(alone, name)[0]
            np.testing.assert_allclose(x, y, rtol=0, atol=1e-12 * np.abs(y).max())


@pytest.mark.parametrize(
    "case", ["trig", "foh", "rigid mode", "pad", "some dofs"], ids=lambda case: case
)
def test_batch_in_chunks_is_each_case_alone(case):
    """A batch larger than one chunk of spectra (`solver.CHUNK_BYTES`): the chunks' u and v
    written straight into the batch's arrays (or copied there where time-domain terms or a
    padding follow the inverse FFT) equal each case solved alone."""
    n_t = 1024
    K = np.array([[2.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 1.0]]) * 400.0
    if case == "rigid mode":
        K = np.array([[1.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 1.0]]) * 400.0
    system = sd.System(np.diag([1.0, 2.0, 1.5]), 0.01 * K, K)
    batch = solver.CHUNK_BYTES // (16 * 3 * n_t) * 2 + 3  # two full chunks and part of one
    rng = np.random.default_rng(7)
    t = np.arange(n_t) * 0.01
    forces = rng.standard_normal((batch, 3, n_t))
    u0, v0 = rng.standard_normal((batch, 3)), rng.standard_normal((batch, 3))
    options = {"interpolation": "foh" if case == "foh" else "trig"}
    if case == "pad":
        options["pad"] = 100
    if case == "some dofs":
        options["dofs"] = [2, 0]
    together = sd.solve(system, t, forces, u0, v0, **options)
    for b in range(0, batch, 7):
        alone = sd.solve(system, t, forces[b], u0[b], v0[b], **options)
        for name in "uva":
            expected = getattr(alone, name)
            np.testing.assert_allclose(
                getattr(together, name)[b], expected, rtol=0, atol=1e-12 * np.abs(expected).max()
            )
