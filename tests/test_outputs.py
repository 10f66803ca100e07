"""`specdyn.outputs.model_peak_rows`: the peaks table of a model file's [output] summary,
against the closed form of an undamped oscillator's free vibration."""

from types import SimpleNamespace

import numpy as np
import pytest

import specdyn as sd
from specdyn._errors import InputError
from specdyn.outputs import model_peak_rows


def model(system, **given):
    fields = dict(system=system, dofs=None, ground=None, drifts=False, storey_heights=None)
    return SimpleNamespace(**(fields | given | {"path": "m.toml"}))


def oscillator():
    """u = u0 cos(w t) with w = 3 rad/s, u0 = 0.2, sampled so that no sample is at a peak
    of v = -u0 w sin(w t) (t = pi / 6 s) or of |a| after t = 0."""
    system = sd.System([[1.0]], [[0.0]], [[9.0]])
    t = np.linspace(0.0, 1.0, 12)
    return system, t, sd.solve(system, t, np.zeros((1, t.size)), [0.2], [0.0], method="modal")


def test_the_continuous_peaks_of_free_vibration():
    system, t, response = oscillator()
    rows = model_peak_rows(model(system), response)
    assert [(q, d) for q, d, _, _ in rows] == [("u", 1), ("v", 1), ("a", 1)]
    peaks = [p for _, _, p, _ in rows]
    times = [w for _, _, _, w in rows]
    np.testing.assert_allclose(peaks, [0.2, 0.2 * 3, 0.2 * 9], rtol=1e-9)
    np.testing.assert_allclose(times, [0.0, np.pi / 6, 0.0], atol=1e-9)


def test_the_peaks_of_the_samples_only():
    system, t, response = oscillator()
    rows = model_peak_rows(model(system), response, samples_only=True)
    v = 0.2 * 3 * np.abs(np.sin(3 * t))  # the closed form at the samples
    assert rows[1][0] == "v"
    np.testing.assert_allclose(rows[1][2], v.max(), rtol=1e-9)
    assert rows[1][2] < 0.6 * (1 - 1e-3)  # below the continuous peak: none at pi/6


def test_the_model_dofs_choose_the_rows():
    system = sd.System(np.eye(2), np.zeros((2, 2)), [[2.0, -1.0], [-1.0, 2.0]])
    t = np.linspace(0.0, 2.0, 41)
    response = sd.solve(system, t, np.zeros((2, t.size)), [0.0, 0.1], [0.0, 0.0], method="modal")
    rows = model_peak_rows(model(system, dofs=[1]), response, samples_only=True)
    assert [(q, d) for q, d, _, _ in rows] == [("u", 2), ("v", 2), ("a", 2)]
    np.testing.assert_allclose(rows[0][2], np.abs(response.u[1]).max(), rtol=1e-15)


@pytest.mark.parametrize("given", [{"drifts": True}, {"storey_heights": np.array([3.0, 3.0])}])
def test_rows_of_every_dof_need_the_response_of_every_dof(given):
    system = sd.System(np.eye(2), np.zeros((2, 2)), [[2.0, -1.0], [-1.0, 2.0]])
    t = np.linspace(0.0, 2.0, 41)
    response = sd.solve(
        system, t, np.zeros((2, t.size)), [0.0, 0.1], [0.0, 0.0], method="modal", dofs=[1]
    )
    with pytest.raises(
        InputError, match=r"^m.toml: \[output\] summary needs the response of every dof$"
    ):
        model_peak_rows(model(system, **given), response)
