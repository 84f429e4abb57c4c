"""
Second-order work on proportional strain paths (paper Fig. 15)
==============================================================

Proportional strain paths deps2 = R deps1 after the isotropic compression to 200 kPa. For R
below a critical value the conjugate stress s1 + R s2 passes through a peak, a limit state
inside the Mohr-Coulomb limit; there the second-order work d2W = dsigma : deps changes sign
(diffuse failure), as the paper says after its Fig. 15.
"""
import matplotlib.pyplot as plt

import hmicro
from hmicro import stability as st

mat = hmicro.HModel.paper_table2(ndir=36)
fig, ax = plt.subplots(1, 2, figsize=(9, 3.6))
for R in (-1.0, -1.5, -2.0):
    res = hmicro.lab.proportional_strain(mat, p0=200e3, R=R, axial_strain=0.05, steps=250)
    e1 = 100*res.axial_strain
    line, = ax[0].plot(e1, st.conjugate_stress(res, R)/1e3, label=f"R = {R}")
    i = st.limit_state(res, R)
    if i is not None:
        ax[0].plot(e1[i], st.conjugate_stress(res, R)[i]/1e3, "o", color=line.get_color())
    ax[1].plot(e1[1:], st.second_order_work(res), color=line.get_color())
ax[0].set(xlabel="axial strain (%)", ylabel="s1 + R s2 (kPa)", title="limit states (dots)")
ax[1].axhline(0, color="k", lw=0.8)
ax[1].set(xlabel="axial strain (%)", ylabel="normalised d2W", title="second-order work")
ax[0].legend()
for a in ax:
    a.grid(alpha=0.3)
fig.tight_layout()
