"""The peak search of a bank of oscillators (`specdyn.peaks`): its two screens of where a
peak between samples may lie give the same peaks, bracketed by exact states on a finer grid.
"""

from pathlib import Path

import numpy as np
import pytest

import specdyn as sd
from reference import fine_responses
from specdyn.peaks import LOOSE_FRACTION, PeakSearch, pieces_per_step
from specdyn.sam.oscillators import oscillator_states

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def elcentro():
    data = np.loadtxt(EXAMPLES / "elcentro-ns.csv", delimiter=",", skiprows=1)
    return data[:, 0], data[:, 1]


def searched_peaks(t, ag, periods, zetas, hold, loose_fraction):
    """sd, sv, sa (len(zetas), len(periods)) by a `PeakSearch` of that `loose_fraction`
    over the oscillators of a response spectrum (ordered by their pieces per step)."""
    dt = t[1] - t[0]
    omega = np.tile(2 * np.pi / periods, len(zetas))
    c = 2 * np.repeat(zetas, periods.size) * omega
    order = np.argsort(pieces_per_step(omega, dt), kind="stable")
    search = PeakSearch(omega.size, loose_fraction=loose_fraction)
    for states in oscillator_states(-ag, dt, omega[order], c[order], hold):
        search.add(states)
    peaks = np.empty((3, omega.size))
    peaks[:, order] = search.finish()
    return peaks.reshape(3, len(zetas), periods.size)


@pytest.mark.parametrize("hold", ["foh", "zoh"])
@pytest.mark.parametrize("loose", [0.0, LOOSE_FRACTION, np.inf])
def test_heavily_damped_oscillators_through_either_screen(loose, hold):
    # critically and over-damped oscillators (their bounds over the whole record are loose):
    # every row screened piece by piece (0), the default, and none (inf): each peak lies
    # between the largest exact state on a 64 times finer grid and that plus its curvature
    # allowance (v has kinks at the samples here: a parabola through the peak would not do)
    t, ag = elcentro()
    t, ag = t[:600], ag[:600]
    periods = np.array([0.05, 0.3, 4.0])
    zetas = [1.0, 2.5]
    found = searched_peaks(t, ag, periods, zetas, hold, loose)
    if loose == LOOSE_FRACTION:  # the default: what response_spectrum gives
        spectrum = sd.response_spectrum(t, ag, periods, zetas, interpolation=hold, overdamped=True)
        for k, quantity in enumerate(("sd", "sv", "sa")):
            np.testing.assert_array_equal(getattr(spectrum, quantity), found[k])
    for k, zeta in enumerate(zetas):
        for j, period in enumerate(periods):
            responses = fine_responses(t, ag, period, zeta, 64, hold)
            for q, (quantity, y) in enumerate(zip(("sd", "sv", "sa"), responses)):
                value = found[q, k, j]
                low = np.abs(y).max()
                # second differences not across a sample of the record (held samples: y may
                # have a kink there, and a largest value at a kink is a sample)
                across = np.arange(1, y.size - 1) % 64 == 0
                allowance = 0.5 * np.abs(np.diff(y, 2)[~across]).max()
                assert low * (1 - 1e-9) <= value <= low + allowance, (quantity, zeta, period)
                assert allowance < 2e-2 * low  # the bracket is tight (a fast mode: curvature)
