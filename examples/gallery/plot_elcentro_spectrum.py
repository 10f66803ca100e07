"""
El Centro: base excitation and a response spectrum
==================================================

A 3-storey shear building under the El Centro 1940 N-S record (shipped with the examples):
relative displacements, absolute accelerations, drifts and base shear, and the record's
response spectra for 2, 5 and 10 % damping, with the peaks between samples exact.
"""

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import specdyn as sd

try:
    here = Path(__file__).resolve().parent.parent  # examples/
except NameError:  # run by sphinx-gallery, in examples/gallery
    here = Path.cwd().parent
t, ag = np.loadtxt(here / "elcentro-ns.csv", delimiter=",", skiprows=1, unpack=True)

building = sd.System.shear_building([2e4, 2e4, 1.5e4], [4e7, 3e7, 2e7], damping=0.05)
force = -np.outer(building.M @ np.ones(3), ag)  # f = -M r a_g: response relative to ground
res = sd.solve(building, t, force, interpolation="foh")
out = sd.outputs.ground_motion_outputs(building, res, ag)
for quantity, dof, peak, time in sd.outputs.peak_table(res.t, {"u": res.u, **out})[:6]:
    print(f"{quantity:10s} dof {dof}: peak {peak:.4g} at t = {time:.2f} s")

periods = np.geomspace(0.05, 5.0, 200)
spectrum = sd.response_spectrum(t, ag, periods, damping=[0.02, 0.05, 0.10])

fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4))
left.plot(t, res.u[2] * 100, lw=0.8, label="roof")
left.plot(t, out["drift"][0] * 100, lw=0.8, label="storey 1 drift")
left.set_xlabel("t [s]")
left.set_ylabel("[cm]")
left.legend(fontsize="small")
for zeta, psa in zip(spectrum.damping, spectrum.psa):
    right.loglog(spectrum.periods, psa / 9.80665, label=f"{zeta:.0%}")
right.set_xlabel("period [s]")
right.set_ylabel("PSA [g]")
right.legend(title="damping", fontsize="small")
fig.tight_layout()
plt.show()
