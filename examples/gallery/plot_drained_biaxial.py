"""
Drained biaxial compression (paper Figs 9-10)
=============================================

The H-microdirectional model with the paper's Table 2 (SI units, grain radius 1 mm, 90
directions), isotropically compressed to 200 kPa, then compressed axially at constant lateral
stress to 10 % axial strain. The peak comes at a small strain and is followed by softening; the
volume contracts first, then dilates.
"""
import matplotlib.pyplot as plt
import numpy as np

import hmicro

mat = hmicro.HModel.paper_table2()
res = hmicro.lab.drained_biaxial(mat, p0=200e3, axial_strain=0.10, steps=1000)

i = int(np.argmax(res.q))
s1, s2 = res.sigma1[i], res.sigma2[i]
phi = np.degrees(np.arcsin((s1 - s2)/(s1 + s2)))
print(f"peak q = {res.q[i]/1e3:.1f} kPa at {100*res.axial_strain[i]:.2f} % axial strain, "
      f"phi_m = {phi:.1f} deg (paper: about 2 %, 31 deg)")

fig, ax = plt.subplots(1, 2, figsize=(9, 3.6))
ax[0].plot(100*res.axial_strain, res.q/1e3)
ax[0].plot(100*res.axial_strain[i], res.q[i]/1e3, "o")
ax[0].set(xlabel="axial strain (%)", ylabel="q = s1 - s2 (kPa)", title="Fig. 9")
ax[1].plot(100*res.axial_strain, 100*res.volumetric_strain)
ax[1].set(xlabel="axial strain (%)", ylabel="volumetric strain (%), contraction > 0",
          title="Fig. 10")
for a in ax:
    a.grid(alpha=0.3)
fig.tight_layout()
