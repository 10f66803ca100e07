"""
Benchmarks: the SAM against lsim
================================

The run of record, ``benchmarks/RESULTS.md`` (made by ``python benchmarks/run.py``): time
of a solve of the paper's 3-dof system under a random force, against the number of
samples, for the SAM (trigonometric and first-order-hold readings), its FFT floor (the
forward and inverse transforms alone) and ``scipy.signal.lsim`` (first-order hold, the
exact reference). This page reads that file; it does not time anything itself.
"""

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

try:
    results = Path(__file__).resolve().parent.parent.parent / "benchmarks" / "RESULTS.md"
except NameError:  # run by sphinx-gallery, in examples/gallery
    results = Path.cwd().parent.parent / "benchmarks" / "RESULTS.md"

rows = []
for line in results.read_text().splitlines():
    cells = [c.strip() for c in line.strip().strip("|").split("|")]
    if len(cells) > 8 and cells[0].isdigit() and cells[6] == "lsim (foh)":
        n = int(cells[0])
        trig, foh, floor, lsim = (float(cells[i]) for i in (1, 2, 3, 7))
        rows.append((n, trig, foh, floor, lsim))
n, trig, foh, floor, lsim = np.array(rows).T
print(f"{len(rows)} sizes from {results.name}; lsim / sam foh: {np.round(lsim / foh, 1)}")

fig, ax = plt.subplots(figsize=(7, 4.5))
ax.loglog(n, lsim, "o-", label="scipy.signal.lsim (foh)")
ax.loglog(n, foh, "s-", label="specdyn sam, foh")
ax.loglog(n, trig, "^-", label="specdyn sam, trig")
ax.loglog(n, floor, "k--", label="FFT floor")
ax.set_xlabel("samples N")
ax.set_ylabel("time per solve [ms]")
ax.legend()
ax.grid(True, which="both", alpha=0.3)
fig.tight_layout()
plt.show()
