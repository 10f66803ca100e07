"""
Frames of continuous members
============================

Two frames whose members keep their exact dynamic stiffness (no mesh):

1. a portal frame released from an initial sway (the static shape of a lateral load at the
   beam level, the columns' and beam's interiors in their static shape) and then pushed by
   a lateral force pulse; its natural frequencies come from the Wittrick-Williams count;
2. a rod whose far end is a throw-off (semi-infinite) member of its own properties: a
   suddenly applied end force sends one wave down the rod and it never comes back, so the
   loaded end moves as the end of a semi-infinite rod, F t / (rho A c).

Run: ``python examples/gallery/plot_frame.py``.
"""

import numpy as np

import specdyn as sd

# -- 1. a steel portal frame: columns 3 m, beam 4 m ------------------------------------
E, rho = 210e9, 7850.0
column = dict(E=E, A=5.38e-3, I=5.79e-5, rho=rho)  # a HEB 160
beam = dict(E=E, A=7.81e-3, I=1.93e-4, rho=rho)  # an IPE 270 (kg/m: rho A)
frame = sd.Frame()
a = frame.node(0.0, 0.0, fix="ux uy rz")
b = frame.node(0.0, 3.0)
c = frame.node(4.0, 3.0)
d = frame.node(4.0, 0.0, fix="ux uy rz")
frame.beam(a, b, **column)
frame.beam(b, c, **beam)
frame.beam(c, d, **column)
frame.mass(b, 800.0)  # the floor's share at each joint (kg)
frame.mass(c, 800.0)
omega = frame.natural_frequencies(4)
print("natural frequencies [Hz]:", (omega / (2 * np.pi)).round(3).tolist())

# initial sway: the static shape of 10 kN at the beam level
push = np.zeros(frame.n_dof)
push[frame.dof(b, "ux")] = 10e3
u0 = np.linalg.solve(frame.dynamic_stiffness(0.0).real, push)
t = np.arange(2048) * 2e-4  # 0.41 s
force = np.zeros((frame.n_dof, t.size))
force[frame.dof(c, "ux")] = 5e3 * np.sin(np.pi * t / 0.05) ** 2 * (t < 0.05)
res = sd.solve(frame, t, force, u0=u0)
sway = res.u[frame.dof(b, "ux")]
print(
    f"sway: starts at {sway[0] * 1e3:.3f} mm, peak {np.abs(sway).max() * 1e3:.3f} mm; "
    f"error estimate {res.info['error_estimate'] * 1e3:.1e} mm"
)

# -- 2. a rod with a throw-off end ------------------------------------------------------
rod = dict(E=E, A=1e-3, rho=rho)
wave = sd.Frame()
p = wave.node(0.0, 0.0, fix="uy")
q = wave.node(5.0, 0.0, fix="uy")
wave.rod(p, q, **rod)
wave.semi_infinite(q, angle=0.0, **rod)
speed = np.sqrt(E / rho)
tw = np.arange(512) * (4 * 5.0 / speed) / 512
f = np.zeros((wave.n_dof, tw.size))
f[wave.dof(p, "ux")] = 1e3
passing = sd.solve(wave, tw, f)
impedance = rho * rod["A"] * speed
print(
    "loaded end against F t / (rho A c):",
    f"{np.abs(passing.u[wave.dof(p, 'ux')] - 1e3 * tw / impedance).max():.1e} m",
)

import matplotlib.pyplot as plt  # noqa: E402

fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.5))
ax1.plot(t, sway * 1e3)
ax1.set_xlabel("t [s]")
ax1.set_ylabel("sway at the beam [mm]")
ax1.set_title("portal frame: initial sway, then a pulse")
ax2.plot(tw * 1e3, passing.u[wave.dof(p, "ux")] * 1e6, label="loaded end")
ax2.plot(tw * 1e3, passing.u[wave.dof(q, "ux")] * 1e6, label="5 m along (wave arrives)")
ax2.set_xlabel("t [ms]")
ax2.set_ylabel("u [um]")
ax2.set_title("rod with a throw-off end")
ax2.legend()
fig.tight_layout()
