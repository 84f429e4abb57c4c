"""
Drained triaxial compression with the microdirectional model (paper Figs 3-5)
=============================================================================

The 3D microdirectional model of the paper's section 2 with Table 1 (and this project's contact
density DENS and fabric rate LAMBDA, which the paper does not give), drained triaxial
compression at three confining pressures with the same constants: hardening without softening,
and a plastic limit that grows with the confining pressure.
"""
import matplotlib.pyplot as plt

import hmicro

mat = hmicro.MicroDirectional.paper_table1()
fig, ax = plt.subplots(1, 2, figsize=(9, 3.6))
for p0 in (109e3, 200e3, 300e3):
    res = hmicro.lab.drained_triaxial(mat, p0=p0, axial_strain=0.15, steps=300)
    ax[0].plot(100*res.axial_strain, res.q/1e3, label=f"{p0/1e3:.0f} kPa")
    ax[1].plot(100*res.axial_strain, 100*res.volumetric_strain)
ax[0].set(xlabel="axial strain (%)", ylabel="q = s1 - s3 (kPa)")
ax[1].set(xlabel="axial strain (%)", ylabel="volumetric strain (%), contraction > 0")
ax[0].legend(title="confining pressure")
for a in ax:
    a.grid(alpha=0.3)
fig.tight_layout()
