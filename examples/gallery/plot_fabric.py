"""
Opening angle of the hexagons (paper Fig. 11)
=============================================

The fabric of the H-model is the state of one hexagon per direction. At 2 % axial strain of the
drained biaxial test, the hexagons along the axial direction (theta near 0 or 180 deg) have
opened (alpha has grown) and those along the lateral direction have closed; many of the
laterally oriented ones carry no force any more (open contacts, marked).
"""
import matplotlib.pyplot as plt
import numpy as np

import hmicro

mat = hmicro.HModel.paper_table2()
res = hmicro.lab.drained_biaxial(mat, p0=200e3, axial_strain=0.02, steps=200,
                                 fabric_at=(0.0, 0.02))
f0, f2 = res.fabric(res.fabric_indices[0]), res.fabric(-1)
theta = np.concatenate([f2["theta"], f2["theta"] + np.pi])   # n and -n are the same hexagon
alpha0 = np.degrees(np.tile(f0["alpha"], 2))
alpha2 = np.degrees(np.tile(f2["alpha"], 2))
open_ = np.tile(f2["regime"] == 2, 2)

fig = plt.figure(figsize=(5, 5))
ax = fig.add_subplot(projection="polar")
ax.plot(np.append(theta, theta[0]), np.append(alpha0, alpha0[0]), "k--", label="initial")
ax.plot(np.append(theta, theta[0]), np.append(alpha2, alpha2[0]), label="2 % axial strain")
ax.plot(theta[open_], alpha2[open_], "r.", label="open (no force)")
ax.set_rlim(38, 46)
ax.set_title("opening angle alpha (deg) against the direction theta")
ax.legend(loc="lower left", fontsize=8)
fig.tight_layout()
print(f"open hexagons at 2 %: {100*np.mean(f2['regime'] == 2):.0f} %")
