"""Make tests/data/reference_paths.npz: UMAT outputs on a fixed set of strain paths.

The file pins the kernel's numbers: tests/kernel/test_reference_paths.py replays the same paths and
compares stress, STATEV and DDSDDE with what is stored here (a refactoring or a speed change
must keep them to 1e-13 relative; the test also reports whether they are bit-identical).
Regenerate only for a deliberate change of the physics, and say so in the commit:

    python tools/make_reference_paths.py tests/data/reference_paths.npz
"""
from __future__ import annotations

import sys

import numpy as np

import hmicro


def paths():
    """(name, material, ntens, list of strain increments): seeded, with shear, unloading and
    increments from 1e-5 to 2e-2 (sub-incremented, on the scalar path)."""
    rng = np.random.default_rng(20261215)
    out = []
    h = hmicro.HModel.paper_table2()
    for name, scale, n in (("hmodel_small", 1e-4, 60), ("hmodel_fe", 2e-3, 30),
                           ("hmodel_substeps", 1.5e-2, 6)):
        incs = []
        for i in range(n):
            d = np.zeros(4)
            d[0] = -scale*(1.0 if i < 2*n//3 else -0.5)        # compression then unloading
            d[1:] = scale*rng.uniform(-0.4, 0.4, 3)*np.array([1.0, 0.0, 1.0])
            incs.append(d)
        out.append((name, h, 4, incs))
    for theta_e in (0.0, 40.0):
        m = hmicro.MicroDirectional.paper_table1(theta_e=theta_e, ndir=43)
        incs = []
        for i in range(25):
            d = np.zeros(6)
            d[2] = -2e-4*(1.0 if i < 18 else -0.5)
            d[[0, 1, 3, 4, 5]] = 2e-4*rng.uniform(-0.4, 0.4, 5)
            incs.append(d)
        out.append((f"microdir_theta{int(theta_e)}", m, 6, incs))
    return out


def run(material, ntens, incs):
    """Stress, STATEV and DDSDDE after every increment."""
    point = hmicro.MaterialPoint(material, p0=200e3, ntens=ntens)
    s, st, dd = [], [], []
    for d in incs:
        stress, ddsdde = point.update(d)
        s.append(stress.copy())
        st.append(point.statev.copy())
        dd.append(np.array(ddsdde))
    return np.array(s), np.array(st), np.array(dd)


def main(argv):
    data = {}
    for name, mat, ntens, incs in paths():
        s, st, dd = run(mat, ntens, incs)
        data[f"{name}/stress"] = s
        data[f"{name}/statev"] = st
        data[f"{name}/ddsdde"] = dd
    np.savez_compressed(argv[1], **data)
    print(f"wrote {argv[1]}: {len(data)//3} paths")


if __name__ == "__main__":
    main(sys.argv)
