"""
A batch of records on a dask cluster
====================================

Solve one model for 400 records generated lazily as a dask array, on a small local
cluster, and reduce to per-record peaks without holding the batch in one array. (Here the
cluster runs in threads so that the example runs inside the documentation build; for real
work use ``LocalCluster(n_workers=..., processes=True)`` or ``Client("tcp://...")``.)
"""

import dask.array as da
import matplotlib.pyplot as plt
import numpy as np
from distributed import Client, LocalCluster

import specdyn as sd

building = sd.System.shear_building([2e4, 2e4, 1.5e4], [4e7, 3e7, 2e7], damping=0.05)
t = 0.01 * np.arange(2048)
rng = da.random.default_rng(1)
forces = rng.standard_normal((400, 3, t.size), chunks=(50, 3, t.size)) * 1e4

with (
    LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster,
    Client(cluster),
):
    res = sd.solve(building, t, forces, interpolation="foh")  # lazy
    print(type(res.u).__name__, res.u.shape, "chunks along the batch:", res.u.chunks[0])
    peaks = np.abs(res.u).max(axis=-1).compute()  # (400, 3)

# the same records solved in one numpy batch: equal
local = sd.solve(building, t, forces.compute(), interpolation="foh")
print("largest difference:", np.abs(peaks - np.abs(local.u).max(axis=-1)).max())

fig, ax = plt.subplots(figsize=(6, 4))
ax.hist(peaks[:, 2] * 1e3, bins=30)
ax.set_xlabel("roof peak displacement [mm]")
ax.set_ylabel("records")
fig.tight_layout()
plt.show()
