"""
A non-proportional damper
=========================

A 3-storey shear frame with one viscous damper in the first storey: C is not proportional
to M or K, so the modes of (K, M) do not decouple it. The SAM solves it in the complex
modes of the first-order form; `statespace` (matrix exponentials) checks it.
Run: ``python examples/gallery/plot_nonproportional.py``.
"""

import matplotlib.pyplot as plt
import numpy as np

import specdyn as sd

mass = np.diag([2.0e4, 2.0e4, 1.5e4])  # kg
k = 3.0e7  # N/m per storey
stiffness = k * np.array([[2.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 1.0]])
damping = np.zeros((3, 3))
damping[0, 0] = 4.0e5  # N s/m: one damper between the ground and floor 1
system = sd.System(mass, damping, stiffness)
print(system.summary())

dt, n = 0.005, 2048
t = np.arange(n) * dt
force = np.zeros((3, n))
force[2] = 1.0e5 * np.sin(2 * np.pi * 1.5 * t) * (t < 3.0)  # a 1.5 Hz shaker on the roof, 3 s

sam = sd.solve(system, t, force, method="sam", interpolation="foh")
reference = sd.solve(system, t, force, method="statespace", interpolation="foh")
difference = np.abs(sam.u - reference.u).max() / np.abs(reference.u).max()
print(f"sam (foh) vs statespace (foh): max difference {difference:.2e} of the peak")

fig = sam.plot(quantities="uv", units={"length": "m", "time": "s"})
fig.axes[0].set_title("3-storey frame, one damper in storey 1 (non-proportional), SAM")
plt.show()
