"""Model building (`specdyn.build`: sd.rayleigh, sd.rayleigh_from_ratios,
sd.rayleigh_from_mode_ratios, sd.shear_building, sd.modal_damping) and the layering of
the model's modules (matrices, modal analysis, first-order form, damping numerics below
`specdyn.system`; `specdyn.build` above it)."""

import numpy as np
import pytest
import scipy.linalg
import scipy.sparse
from hypothesis import given
from hypothesis import strategies as st

import specdyn as sd
from systems import SHEAR_MASSES as MASSES
from systems import SHEAR_STOREYS as STOREYS
from systems import shear_stiffness_by_hand as stiffness_by_hand
from test_layout import imports_of, module_names

M3 = np.diag([1.0, 2.0, 1.5])
K3 = 1e4 * np.array([[2.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 1.0]])


def plain_modal_ratios(M, C, K):
    """zeta_k = phi_k^T C phi_k / (2 omega_k) of the mass-normalised modes of (K, M)."""
    omega2, phi = scipy.linalg.eigh(K, M)
    omega = np.sqrt(omega2)
    return omega, np.einsum("ik,ij,jk->k", phi, C, phi) / (2 * omega)


def same_model(a, b):
    for x, y in ((a.M, b.M), (a.C, b.C), (a.K, b.K)):
        x, y = (z.toarray() if scipy.sparse.issparse(z) else z for z in (x, y))
        assert x.tobytes() == y.tobytes()
    assert a.rayleigh_coefficients == b.rayleigh_coefficients
    assert a.truncated == b.truncated


@pytest.mark.parametrize(
    "name, args, kwargs",
    [
        ("rayleigh", (M3, K3, 0.3, 0.002), {}),
        ("rayleigh_from_ratios", (M3, K3, (10.0, 0.05), (100.0, 0.02)), {}),
        ("rayleigh_from_mode_ratios", ([1.0, 2.0, 1.5], K3, (1, 3), (0.05, 0.05)), {}),
        ("shear_building", ([1e5, 1e5, 8e4], [2e8, 1e8, 1e8]), {"damping": 0.05}),
        ("shear_building", ([1e5, 1e5], [2e8, 1e8]), {}),
        ("modal_damping", (M3, K3, [0.01, 0.02, 0.5]), {}),
        ("modal_damping", (M3, K3, 1.5), {"overdamped": True}),
    ],
)
def test_each_function_is_its_classmethod(name, args, kwargs):
    built = getattr(sd, name)(*args, **kwargs)
    assert type(built) is sd.System
    same_model(built, getattr(sd.System, name)(*args, **kwargs))


def test_the_truncation_keywords_go_through():
    n = 40
    K = scipy.sparse.diags([-np.ones(n - 1), 2 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1]) * 1e4
    M = scipy.sparse.identity(n)
    built = sd.rayleigh_from_mode_ratios(M, K, (1, 3), (0.05, 0.05), n_modes=5)
    assert built.truncated and built.modes.omega.size == 5
    full = sd.rayleigh_from_mode_ratios(M.toarray(), K.toarray(), (1, 3), (0.05, 0.05))
    np.testing.assert_allclose(built.rayleigh_coefficients, full.rayleigh_coefficients, rtol=1e-9)
    assert sd.rayleigh(M, K, 0.1, 1e-3, cutoff=50.0).truncated


@given(
    w1=st.floats(0.1, 1e3),
    factor=st.floats(1.01, 100.0),
    z1=st.floats(0.0, 1.0),
    z2=st.floats(0.0, 1.0),
)
def test_rayleigh_from_ratios_meets_both_targets(w1, factor, z1, z2):
    w2 = w1 * factor
    alpha, beta = sd.rayleigh_from_ratios(M3, K3, (w1, z1), (w2, z2)).rayleigh_coefficients
    for w, z in ((w1, z1), (w2, z2)):
        np.testing.assert_allclose(alpha / (2 * w) + beta * w / 2, z, rtol=1e-9, atol=1e-12)


def test_rayleigh_from_mode_ratios_gives_the_ratios_in_those_modes():
    system = sd.rayleigh_from_mode_ratios(M3, K3, (1, 3), (0.02, 0.05))
    omega, zeta = plain_modal_ratios(M3, system.C, K3)
    np.testing.assert_allclose(zeta[[0, 2]], [0.02, 0.05], rtol=1e-10)
    alpha, beta = system.rayleigh_coefficients
    np.testing.assert_allclose(system.C, alpha * M3 + beta * K3, rtol=1e-14)
    np.testing.assert_allclose(zeta[1], alpha / (2 * omega[1]) + beta * omega[1] / 2, rtol=1e-10)


def test_shear_building_and_modal_damping_against_the_matrices_by_hand():
    m, k = np.array([3.0, 2.0, 1.0]), np.array([300.0, 200.0, 100.0])
    by_hand = np.array([[500.0, -200.0, 0.0], [-200.0, 300.0, -100.0], [0.0, -100.0, 100.0]])
    building = sd.shear_building(m, k, damping=[0.01, 0.03, 0.07])
    np.testing.assert_array_equal(building.M, np.diag(m))
    np.testing.assert_array_equal(building.K, by_hand)
    _, zeta = plain_modal_ratios(np.diag(m), building.C, by_hand)
    np.testing.assert_allclose(zeta, [0.01, 0.03, 0.07], rtol=1e-10)
    assert not sd.shear_building(m, k).C.any()


@pytest.mark.parametrize(
    "call, error, message",
    [
        (lambda: sd.rayleigh(M3, np.eye(2), 1.0, 1.0), ValueError, r"same shape"),
        (
            lambda: sd.rayleigh_from_ratios(M3, K3, (10.0, 5.0), (100.0, 0.03)),
            ValueError,
            r"damping ratio",
        ),
        (
            lambda: sd.rayleigh_from_ratios(M3, K3, (10.0, 0.1), (10.0, 0.03)),
            ValueError,
            r"positive and different",
        ),
        (
            lambda: sd.rayleigh_from_mode_ratios(M3, K3, (1, 4), (0.05, 0.05)),
            ValueError,
            r"`mode_numbers` must be two mode numbers from 1 to 3",
        ),
        (lambda: sd.shear_building([1.0, -1.0], [1.0, 1.0]), ValueError, r"must be positive"),
        (lambda: sd.modal_damping(M3, K3, [0.1, 0.2]), ValueError, r"expected 1 or 3"),
        # the plain functions have the current names only
        (
            lambda: sd.rayleigh_from_mode_ratios(M3, K3, modes=(1, 2), ratios=(0.05, 0.05)),
            TypeError,
            r"modes",
        ),
    ],
)
def test_bad_input_is_refused(call, error, message):
    with pytest.raises(error, match=message):
        call()


#: The model's lower modules: none of them may reach `specdyn.system`.
BELOW_THE_MODEL = (
    "specdyn.matrices",
    "specdyn.modal_analysis",
    "specdyn.first_order_form",
    "specdyn.frequency_response",
    "specdyn.damping",
    "specdyn.buildings",
    "specdyn.factories",
    "specdyn.report",
)


def test_the_model_modules_are_layered():
    known = module_names()
    graph = {name: imports_of(name, path, known) for name, path in known.items()}

    def reachable(start):
        seen, todo = set(), [start]
        while todo:
            for other in graph[todo.pop()] - seen:
                seen.add(other)
                todo.append(other)
        return seen

    for name in BELOW_THE_MODEL:
        assert "specdyn.system" not in reachable(name), name
        assert "specdyn.build" not in reachable(name), name
    assert "specdyn.build" not in reachable("specdyn.system")


def test_the_former_homes_still_give_the_moved_names():
    from specdyn import modal_analysis
    from specdyn.system import DENSE_LIMIT, Modes, characteristic_values, rigid_threshold

    assert Modes is modal_analysis.Modes is sd.Modes
    assert characteristic_values is modal_analysis.characteristic_values
    assert rigid_threshold is modal_analysis.rigid_threshold
    assert DENSE_LIMIT == sd.matrices.DENSE_LIMIT


def test_shear_building_matrices_and_modal_damping():
    building = sd.System.shear_building(MASSES, STOREYS, damping=0.05)
    np.testing.assert_array_equal(building.M, np.diag(MASSES))
    np.testing.assert_array_equal(building.K, stiffness_by_hand())
    np.testing.assert_allclose(building.damping_ratios, 0.05, rtol=1e-12)
    omega2 = scipy.linalg.eigh(stiffness_by_hand(), np.diag(MASSES), eigvals_only=True)
    np.testing.assert_allclose(building.natural_frequencies, np.sqrt(omega2), rtol=1e-12)
    assert not sd.System.shear_building(MASSES, STOREYS).C.any()


@pytest.mark.parametrize(
    "masses, storeys, message",
    [([1.0, 2.0], [1.0], r"same length"), ([1.0, -2.0], [1.0, 1.0], r"must be positive")],
)
def test_bad_shear_building(masses, storeys, message):
    with pytest.raises(ValueError, match=message):
        sd.System.shear_building(masses, storeys)
