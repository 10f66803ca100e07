"""Newmark (`specdyn.newmark`) against the textbook recursion; large sparse models with
truncated modes; its stability limits, refused or warned about with the right hint."""

import re
import warnings

import numpy as np
import pytest
import scipy.linalg
import scipy.sparse
from hypothesis import given
from hypothesis import strategies as st

import reference as ref
import specdyn as sd


def chopra_table_5_4_2(M, C, K, t, p, u0, v0, beta, gamma):
    """Newmark's method for linear systems, Chopra's Table 5.4.2 in matrix form, literally."""
    dt = t[1] - t[0]
    u, v = u0.astype(float), v0.astype(float)
    a = np.linalg.solve(M, p[:, 0] - C @ v - K @ u)  # 1.1
    a1 = M / (beta * dt**2) + gamma / (beta * dt) * C  # 1.3
    a2 = M / (beta * dt) + (gamma / beta - 1) * C
    a3 = (1 / (2 * beta) - 1) * M + dt * (gamma / (2 * beta) - 1) * C
    k_hat = K + a1  # 1.4
    out = [np.concatenate([u, v, a])]
    for i in range(t.size - 1):
        p_hat = p[:, i + 1] + a1 @ u + a2 @ v + a3 @ a  # 2.1
        u_next = np.linalg.solve(k_hat, p_hat)  # 2.2
        v_next = (
            gamma / (beta * dt) * (u_next - u)
            + (1 - gamma / beta) * v
            + dt * (1 - gamma / (2 * beta)) * a
        )  # 2.3
        a = (u_next - u) / (beta * dt**2) - v / (beta * dt) - (1 / (2 * beta) - 1) * a  # 2.4
        u, v = u_next, v_next
        out.append(np.concatenate([u, v, a]))
    return np.array(out).T


@pytest.mark.parametrize("beta", [0.25, 1 / 6])
@pytest.mark.parametrize("sparse", [False, True])
def test_newmark_equals_the_textbook_recursion(paper_matrices, beta, sparse):
    M, C, K = paper_matrices
    t = np.arange(300) * 0.01
    f = np.random.default_rng(1).standard_normal((3, 300))
    u0, v0 = np.array([1e-3, 0, 0]), np.array([0, 1e-3, 0])
    if sparse:  # a truncated System keeps sparse matrices; newmark integrates them in full
        system = sd.System(*(scipy.sparse.csr_matrix(x) for x in (M, C, K)), n_modes=2)
    else:
        system = sd.System(M, C, K)
    res = sd.solve(system, t, f, u0, v0, method="newmark", beta=beta)
    x = chopra_table_5_4_2(M, C, K, t, f, u0, v0, beta, 0.5)
    for block, quantity in enumerate("uva"):
        expected = x[3 * block : 3 * block + 3]
        np.testing.assert_allclose(
            getattr(res, quantity), expected, rtol=0, atol=1e-10 * np.abs(expected).max()
        )


def test_newmark_converges_at_second_order(paper_matrices):
    M, C, K = paper_matrices
    u0, v0 = np.array([1e-3, 0, 0]), np.array([0, 1e-3, 0])
    errors = []
    for n in (500, 1000):
        t = np.arange(n) * (5.0 / n)
        force = np.vstack([np.zeros((2, n)), np.sin(2 * t)])
        exact, _ = ref.dop853(
            M, C, K, t, lambda s: np.vstack([0 * s, 0 * s, np.sin(2 * s)]), u0, v0
        )
        res = sd.solve(sd.System(M, C, K), t, force, u0, v0, method="newmark")
        errors.append(np.abs(res.u - exact).max())
    assert 3.5 < errors[0] / errors[1] < 4.5


@pytest.mark.parametrize(
    "options, message",
    [
        ({"beta": 0}, r"`beta` must be a finite number > 0"),
        ({"gamma": -1}, r"`gamma` must be a finite number >= 0"),
    ],
)
def test_newmark_bad_options(paper_matrices, options, message):
    with pytest.raises(ValueError, match=message):
        sd.solve(
            sd.System(*paper_matrices),
            np.arange(10) * 0.1,
            np.zeros((3, 10)),
            method="newmark",
            **options,
        )


def chain(n, k=1.0e4, m=1.0):
    """A fixed-free chain of n masses and springs, sparse."""
    main = np.full(n, 2 * k)
    main[-1] = k
    K = scipy.sparse.diags(
        [main, -k * np.ones(n - 1), -k * np.ones(n - 1)], [0, 1, -1], format="csr"
    )
    M = scipy.sparse.identity(n, format="csr") * m
    return M, K


def test_truncated_modes_match_the_dense_eigensolver():
    M, K = chain(120)
    system = sd.System(M, 0.001 * K, K, n_modes=12)
    w2 = np.linalg.eigvalsh(K.toarray())[:12]
    np.testing.assert_allclose(system.natural_frequencies, np.sqrt(w2), rtol=1e-9)
    assert system.modes.shapes.shape == (120, 12) and system.is_classically_damped
    np.testing.assert_allclose(
        system.modes.shapes.T @ (M @ system.modes.shapes), np.eye(12), atol=1e-10
    )
    cut = sd.System(M, 0.001 * K, K, cutoff=float(np.sqrt(w2[7]) * 1.0001))
    assert cut.modes.omega.size == 8
    assert "12 of 120 modes" in system.summary() and "static correction" in system.truncation


def test_truncated_sam_equals_truncated_modal_and_is_close_to_the_full_solution():
    n = 60
    M, K = chain(n)
    C = 0.002 * K + 0.05 * M
    t = np.arange(1024) * 0.01
    f = np.zeros((n, t.size))
    f[-1] = 50.0 * (1 - np.cos(0.3 * t))  # slow: the truncated modes respond quasi-statically
    truncated = sd.System(M, C, K, n_modes=8)
    sam = sd.solve(truncated, t, f, method="sam", interpolation="foh")
    modal = sd.solve(truncated, t, f, method="modal")
    np.testing.assert_allclose(sam.u, modal.u, rtol=0, atol=1e-9 * np.abs(modal.u).max())
    np.testing.assert_allclose(sam.a, modal.a, rtol=0, atol=1e-9 * np.abs(modal.a).max())
    # the full model, exactly (matrix exponentials, no modes at all)
    u_full, _ = ref.lsim(M.toarray(), C.toarray(), K.toarray(), t, f, np.zeros(n), np.zeros(n))
    error = np.abs(sam.u - u_full).max() / np.abs(u_full).max()
    without = sam.u - truncated.static_correction(f)
    error_without = np.abs(without - u_full).max() / np.abs(u_full).max()
    assert error < 1e-3 and error_without > 10 * error
    assert sam.info["modes"].startswith("8 of 60 modes")


def test_truncated_systems_refuse_the_methods_that_need_full_matrices():
    M, K = chain(30)
    system = sd.System(M, 0.001 * K, K, n_modes=5)
    for method in ("statespace", "rk4", "rk45"):
        with pytest.raises(
            ValueError, match=r"needs the full matrices; this `system` keeps 5 modes"
        ):
            sd.solve(system, np.arange(8) * 0.01, np.zeros((30, 8)), method=method)


def test_sparse_input_without_truncation_is_the_dense_system(paper_matrices):
    M, C, K = paper_matrices
    sparse = sd.System(*(scipy.sparse.csr_matrix(x) for x in paper_matrices))
    t = np.arange(64) * 0.02
    f = np.random.default_rng(0).standard_normal((3, 64))
    np.testing.assert_allclose(
        sd.solve(sparse, t, f).u, sd.solve(sd.System(M, C, K), t, f).u, rtol=0, atol=1e-15
    )


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"n_modes": 0}, r"`n_modes` must be a whole number from 1 to 30"),
        ({"n_modes": 2.5}, r"`n_modes` must be a whole number"),
        ({"cutoff": -1.0}, r"`cutoff` must be a positive frequency"),
    ],
)
def test_bad_truncation(kwargs, message):
    M, K = chain(30)
    with pytest.raises(ValueError, match=message):
        sd.System(M, 0.001 * K, K, **kwargs)


def test_sparse_mass_not_positive_definite():
    M, K = chain(10)
    bad = M.tolil()
    bad[3, 3] = -1.0
    with pytest.raises(ValueError, match=r"`M` is not positive definite"):
        sd.System(bad.tocsr(), 0.001 * K, K, n_modes=3)


# --- past the stability limit (was a silent wrong answer: issue 25, item 8) ---------------


def test_newmark_past_its_stability_limit_refused():
    # beta = 1/6 with dt w = 10 > sqrt(12): 1.7e136 on main, without a word
    t = np.arange(200) * 0.1
    system = sd.System(1.0, 0.0, 1e4)
    message = (
        r"`dt` = 0\.1 is past the stability limit of Newmark's method with beta = 0\.166667, "
        r"gamma = 0\.5: dt \* omega_max = 10 > 3\.464 \(omega_max = 100 rad/s\); use dt <= 0\.03464"
    )
    with pytest.raises(ValueError, match=message):
        sd.solve(system, t, np.ones(200), method="newmark", beta=1 / 6)
    with pytest.warns(RuntimeWarning, match=message):
        grown = sd.solve(system, t, np.ones(200), method="newmark", beta=1 / 6, allow_unstable=True)
    assert np.abs(grown.u).max() > 1e50  # what was asked for: it grows


@pytest.mark.parametrize("lumped", [True, False])
def test_newmark_limit_of_a_sparse_model_uses_its_highest_frequency(lumped):
    n = 40
    K = scipy.sparse.diags([2 * np.ones(n), -np.ones(n - 1), -np.ones(n - 1)], [0, 1, -1]) * 1e4
    masses = np.linspace(1.0, 2.0, n)
    M = (
        scipy.sparse.diags(masses)
        if lumped
        else scipy.sparse.diags([masses, 0.1 * np.ones(n - 1), 0.1 * np.ones(n - 1)], [0, 1, -1])
    )
    system = sd.System(M.tocsr(), 0 * M.tocsr(), K.tocsr(), modes=3)
    highest = np.sqrt(scipy.linalg.eigh(K.toarray(), M.toarray(), eigvals_only=True)[-1])
    with pytest.raises(ValueError, match="past the stability limit") as caught:
        sd.solve(system, np.arange(10) * 0.05, np.zeros((n, 10)), method="newmark", beta=1 / 6)
    quoted = float(re.search(r"omega_max = ([0-9.e+]+) rad/s", str(caught.value)).group(1))
    assert quoted == pytest.approx(highest, rel=1e-5)


def test_newmark_gamma_below_half_refused():
    t = np.arange(50) * 0.1
    system = sd.System(1.0, 0.0, 1.0)
    with pytest.raises(
        ValueError,
        match=r"`gamma` = 0 < 1/2: Newmark's method with beta = 0\.25, gamma = 0 adds negative",
    ):
        sd.solve(system, t, np.ones(50), method="newmark", gamma=0.0)
    with pytest.warns(RuntimeWarning, match=r"`gamma` = 0\.4 < 1/2"):
        sd.solve(system, t, np.ones(50), method="newmark", gamma=0.4, allow_unstable=True)


def test_newmark_conditionally_stable_within_its_limit_is_warned_and_accurate():
    # linear acceleration within its limit: warned, and the closed form to its own order
    t = np.arange(400) * 0.01
    with pytest.warns(
        RuntimeWarning,
        match=r"only conditionally stable: dt \* omega_max = 0\.02 here, the limit is 3\.464",
    ):
        response = sd.solve(sd.System(1.0, 0.0, 4.0), t, np.ones(400), method="newmark", beta=1 / 6)
    # period error (w dt)^2 / 24: phase w t (w dt)^2 / 24 = 1.3e-4 at t = 4 s
    np.testing.assert_allclose(response.u[0], ref.sdof_step(1.0, 0.0, 4.0, 1.0, t), atol=1e-4)


@given(
    beta=st.floats(0.01, 0.5),
    gamma=st.floats(0.5, 1.0),
    omega_dt=st.floats(0.01, 20.0),
)
def test_newmark_stable_or_refused(beta, gamma, omega_dt):
    """Any (beta, gamma >= 1/2, dt): the response stays bounded (an undamped oscillator under a
    step: |u| <= 2 F/k by energy, with Newmark's period error a margin), or it is refused."""
    w = 10.0
    dt = omega_dt / w
    t = np.arange(300) * dt
    system = sd.System(1.0, 0.0, w * w)
    limit = np.inf if 2 * beta >= gamma else 1 / np.sqrt(gamma / 2 - beta)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # the conditional-stability note
        try:
            response = sd.solve(system, t, np.ones(300), method="newmark", beta=beta, gamma=gamma)
        except ValueError as exc:
            assert omega_dt > limit * (1 - 1e-12) and "past the stability limit" in str(exc)
            return
    assert omega_dt <= limit * (1 + 1e-12)
    # stable (within the limit); near it the spectral radius is 1 with growth at most linear
    assert np.abs(response.u).max() <= 50 * 2 / w**2


def test_newmarks_hint_is_right_for_its_gamma():
    t = np.arange(100) * 0.01
    system = sd.System(1.0, 0.0, 4.0)
    # gamma = 1.5: unconditionally stable needs beta >= 0.75, not 1/4
    with pytest.warns(RuntimeWarning) as caught:
        sd.solve(system, t, np.ones(100), method="newmark", beta=0.5, gamma=1.5)
    message = str(caught[0].message)
    assert "beta >= gamma / 2 = 0.75 (unconditionally stable for this gamma)" in message
    assert "1/4" not in message
    with pytest.warns(RuntimeWarning, match=r"beta = 1/4 \(average acceleration"):
        sd.solve(system, t, np.ones(100), method="newmark", beta=1 / 6)
    # past the limit at gamma = 0.9: the hint is beta >= 0.45
    with pytest.raises(ValueError, match=r"or beta >= gamma / 2 = 0\.45 .*allow_unstable=True"):
        sd.solve(sd.System(1.0, 0.0, 1e5), t, np.ones(100), method="newmark", beta=0.2, gamma=0.9)
