"""
The paper's example
===================

The 3-dof system of Lee, Kim & Cho (2005), eqs. (63)-(64): a 4 N step on dof 3 for 1.2 s,
non-zero initial conditions. The SAM with the samples' trigonometric interpolant (the
paper's reading) against the exact solution (modal superposition of the exact step), as in
the paper's Figs. 1-2, and the SAM with the exact piecewise-linear step, which equals the
exact solution to round-off. First, Table 1 reproduced (the paper's values beside ours;
CPU times of this machine). ``specdyn paper`` writes the table and the figures to files.
"""

import matplotlib.pyplot as plt
import numpy as np

import specdyn as sd
from specdyn import paper

system = paper.paper_system()
load = paper.paper_load()
u0, v0 = paper.paper_initial_conditions()
print(system.summary())

rows, _ = paper.table1(repeats=1)
print(paper.table1_markdown(rows))

t = paper.grid(1024)
exact = sd.solve(system, t, load, u0, v0, method="modal")
trig = sd.solve(system, t, load, u0, v0, method="sam", interpolation="trig")
step = sd.solve(system, t, load, u0, v0, method="sam", interpolation="exact")
for name, res in (("trig", trig), ("exact step", step)):
    error = paper.time_averaged_error(res.u, exact.u)
    print(f"SAM ({name}): time-averaged error per dof {np.round(error, 6)} %")

fig, axes = plt.subplots(3, 1, sharex=True, figsize=(7, 7))
for dof, ax in enumerate(axes):
    ax.plot(t, exact.u[dof], "k", lw=1.5, label="exact")
    ax.plot(t, trig.u[dof], "--", lw=1, label="SAM, trig (the paper's)")
    ax.plot(t, step.u[dof], ":", lw=1.5, label="SAM, exact step")
    ax.set_ylabel(f"u{dof + 1} [m]")
axes[0].legend(fontsize="small")
axes[-1].set_xlabel("t [s]")
fig.tight_layout()
plt.show()
