"""A frame that is a mechanism (a free direction that nothing carries: across a rod that
meets a node alone) is refused with the node and dof named, by every entry point that would
meet its singular D(s); the check against the singular values of D(s) itself."""

import numpy as np
import pytest

import specdyn as sd
from specdyn.frame_dofs import loose_dof


def inclined_rod(angle=np.pi / 4):
    frame = sd.Frame()
    a = frame.node(0.0, 0.0, fix="ux uy rz")
    b = frame.node(np.cos(angle), np.sin(angle))
    frame.rod(a, b, E=2.0, A=1.0, rho=1.0)
    return frame, b


def test_entry_points_name_the_loose_dof():
    frame, b = inclined_rod()
    message = r"the frame is a mechanism: .*dof 'ux' of node 1 moving with nothing"
    t = np.linspace(0.0, 1.0, 16)
    with pytest.raises(ValueError, match=message):
        frame.frf([1.0, 2.0])
    with pytest.raises(ValueError, match=message):
        frame.frf(1.0, [1.0, 0.0])
    with pytest.raises(ValueError, match=message):
        sd.solve(frame, t, np.zeros((2, t.size)))
    with pytest.raises(ValueError, match=message):
        sd.solve(frame, t, np.zeros((2, t.size)), method="newmark")
    with pytest.raises(ValueError, match=message):
        frame.natural_frequencies(1)
    with pytest.raises(ValueError, match=message):  # not as a singular mass
        frame.system()
    # a mass at the node carries both directions
    frame.mass(b, 1.0)
    assert loose_dof(frame) is None
    assert frame.frf(1.0).shape == (2, 2)


def frames():
    """(frame, whether it is a mechanism by construction)."""
    out = []
    for angle in (0.3, np.pi / 2, 2.0):
        out.append((inclined_rod(angle)[0], True))
    frame, b = inclined_rod(0.3)
    frame.spring(b, "uy", 1.0)  # uy carries the normal direction with ux's axial share
    out.append((frame, False))
    # a pin-jointed triangle of rods: every free node meets two rods at an angle
    frame = sd.Frame()
    a = frame.node(0.0, 0.0, fix="ux uy")
    b = frame.node(2.0, 0.0, fix="uy")
    c = frame.node(1.0, 1.5)
    for i, j in ((a, b), (b, c), (c, a)):
        frame.rod(i, j, E=1.0, A=1.0, rho=1.0)
    out.append((frame, False))
    # two collinear rods meeting at a free node: the normal direction is loose
    frame = sd.Frame()
    a = frame.node(0.0, 0.0, fix="ux uy")
    b = frame.node(1.0, 1.0)
    c = frame.node(2.0, 2.0, fix="ux uy")
    frame.rod(a, b, E=1.0, A=1.0, rho=1.0)
    frame.rod(b, c, E=3.0, A=1.0, rho=1.0)
    out.append((frame, True))
    # a beam on one side, a throw-off rod and a dashpot on another
    frame = sd.Frame()
    a = frame.node(0.0, 0.0, fix="ux uy rz")
    b = frame.node(1.0, 0.0)
    frame.beam(a, b, E=1.0, A=1.0, I=0.1, rho=1.0)
    frame.semi_infinite(b, E=1.0, A=1.0, rho=1.0, angle=0.7)
    frame.dashpot(b, "uy", 0.3)
    out.append((frame, False))
    return out


@pytest.mark.parametrize(("frame", "mechanism"), frames())
def test_loose_dof_is_where_the_dynamic_stiffness_is_singular(frame, mechanism):
    """Off the imaginary axis D(s) is singular exactly for a mechanism: its smallest
    singular value is round-off (and its null vector the loose direction) or not."""
    s = np.array([0.3 + 2.0j, 1.0 + 0.5j])
    for D in frame.dynamic_stiffness(s):
        _, values, vectors = np.linalg.svd(D)
        assert (values[-1] <= 1e-13 * values[0]) == mechanism
    loose = loose_dof(frame)
    assert (loose is not None) == mechanism
    if mechanism:
        node, name = loose
        null = vectors[-1].conj()
        assert abs(null[frame.dof(node, name)]) >= np.abs(null).max() * (1 - 1e-9)
