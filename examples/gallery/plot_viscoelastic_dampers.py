"""
A frequency-dependent damper
============================

Viscoelastic dampers fitted from a table of moduli, in a 3-storey frame under El Centro.
The damper's storage and loss stiffness were measured (here: a synthetic table) at a dozen
frequencies. `fit_prony` turns them into a Prony series, a static stiffness plus Maxwell
terms; each Maxwell term is a spring in series with a dashpot, so the frame keeps a finite
state space and the SAM solves it exactly (checked against matrix exponentials). The FRF
of the roof shows the damper's effect. Run:
``python examples/gallery/plot_viscoelastic_dampers.py``.
"""

from pathlib import Path

import numpy as np

import specdyn as sd

try:
    here = Path(__file__).resolve().parent.parent  # examples/
except NameError:  # run by sphinx-gallery, in examples/gallery
    here = Path.cwd().parent
table = np.loadtxt(here / "data" / "damper-moduli.csv", delimiter=",", comments="#", skiprows=3)
hz, storage, loss = table.T
fit = sd.fit_prony(2 * np.pi * hz, storage, loss)
print(
    f"Prony fit: static {fit.static:.4g} N/m + {fit.weights.size} Maxwell terms, "
    f"largest relative error {fit.error:.2%} on the table"
)

# a damper in the first storey: the pattern of a spring between the ground and floor 1
pattern = np.zeros((3, 3))
pattern[0, 0] = 1.0
frame = sd.System.shear_building([2.0e4, 2.0e4, 1.5e4], [3.0e7, 3.0e7, 3.0e7], damping=0.02)
system = sd.System(frame.M, frame.C, frame.K + fit.static * pattern, memory=fit.terms(pattern))
print(system.summary())

t, ag = np.loadtxt(here / "elcentro-ns.csv", delimiter=",", skiprows=1, unpack=True)
force = -(system.M @ np.ones(3))[:, None] * ag[None, :]  # base excitation, f = -M r ag
with_dampers = sd.solve(system, t, force, interpolation="foh")
exact = sd.solve(system, t, force, method="statespace")
without = sd.solve(frame, t, force, interpolation="foh")
print(f"sam vs statespace: {np.abs(with_dampers.u - exact.u).max() / np.abs(exact.u).max():.1e}")
print(
    f"roof peak: {np.abs(without.u[2]).max() * 1e3:.1f} mm without the damper, "
    f"{np.abs(with_dampers.u[2]).max() * 1e3:.1f} mm with it"
)

import matplotlib.pyplot as plt  # noqa: E402

fig, (left, middle, right) = plt.subplots(1, 3, figsize=(13, 4))
w = 2 * np.pi * np.geomspace(hz.min() / 2, hz.max() * 2, 200)
model = fit.modulus(w)
left.loglog(hz, storage, "o", label="storage (table)")
left.loglog(hz, loss, "s", label="loss (table)")
left.loglog(w / (2 * np.pi), model.real, "-", label="Prony fit")
left.loglog(w / (2 * np.pi), model.imag, "--", label="Prony fit (loss)")
left.set_xlabel("frequency [Hz]")
left.set_ylabel("stiffness [N/m]")
left.legend(fontsize="small")
hz_frf = np.geomspace(0.3, 20.0, 400)
for label, model_system in (("no damper", frame), ("viscoelastic damper", system)):
    middle.loglog(hz_frf, np.abs(model_system.frf(2 * np.pi * hz_frf)[:, 2, 2]), label=label)
middle.set_xlabel("frequency [Hz]")
middle.set_ylabel("|H33| [m/N]")
middle.legend(fontsize="small")
right.plot(t, without.u[2] * 1e3, lw=0.8, label="no damper")
right.plot(t, with_dampers.u[2] * 1e3, lw=0.8, label="viscoelastic damper")
right.set_xlabel("t [s]")
right.set_ylabel("roof displacement [mm]")
right.legend(fontsize="small")
fig.tight_layout()
plt.show()
