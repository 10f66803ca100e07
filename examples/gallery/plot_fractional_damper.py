"""
A fractional-derivative damper
==============================

An oscillator whose damping force is ``K1 (tau d/dt)^alpha u``. The term
``(s tau)^alpha`` has no finite state space, so time-steppers need the whole history at
every step; the SAM takes it as it is, with a complex frequency: a surrogate (the same
system with the damper's static share) is solved exactly and the smooth rest by an
exponentially windowed FFT, with an error estimate from a second evaluation. Run:
``python examples/gallery/plot_fractional_damper.py``.
"""

import numpy as np

import specdyn as sd

m, k = 1.0, 400.0  # kg, N/m: 20 rad/s
damper = sd.Fractional([[60.0]], tau=0.05, alpha=0.5)  # loss factor tan(alpha pi / 2) = 1
system = sd.System(m, 0.0, k, memory=[damper])
t = 0.01 * np.arange(600)
load = sd.PiecewiseLinear([0.0, 0.5, 0.5], [[50.0, 50.0, 0.0]])  # a 0.5 s push
res = sd.solve(system, t, load, u0=[0.0], v0=[0.5], interpolation="exact")
print(
    f"peak displacement {np.abs(res.u).max() * 1e3:.3f} mm; "
    f"error estimate {res.info['error_estimate']:.1e} m "
    f"({res.info['bands']} alias band pairs)"
)
H = system.frf(2 * np.pi * np.array([1.0, 3.18, 10.0]))
print("|H| at 1, 3.18, 10 Hz:", np.abs(H).round(6).tolist())

import matplotlib.pyplot as plt  # noqa: E402

viscous = sd.solve(sd.System(m, 2 * 0.1 * 20.0 * m, k), t, load, u0=[0.0], v0=[0.5])
fig, ax = plt.subplots(figsize=(7, 3.5))
ax.plot(t, res.u[0] * 1e3, label="fractional damper (alpha = 0.5)")
ax.plot(t, viscous.u[0] * 1e3, "--", label="viscous, 10 %")
ax.set_xlabel("t [s]")
ax.set_ylabel("u [mm]")
ax.legend()
fig.tight_layout()
plt.show()
