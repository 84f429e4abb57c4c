"""Make the lab-data files of examples/fit_drained.toml (run from anywhere):

    python examples/fit_data/make_fit_data.py

Synthetic drained biaxial tests of the H-model at p0 = 100, 200 and 400 kPa, from the
parameters below (not Table 2's), with 1 % noise (Gaussian, standard deviation 1 % of the
largest magnitude of each quantity in each test, fixed seed) on q and the volumetric strain,
written in the lab-data layout (docs/calibration.md) in kPa and %, four significant digits,
as a laboratory would. The fit should find these parameters back within its standard errors.
"""
from pathlib import Path

import numpy as np

import hmicro

#: the parameters the data are made from (the fit does not know them)
TRUE = dict(kn=2.0e6, kt=7.0e5, phi_g=24.0, alpha0=47.0, rg=1e-3, ndir=36)
NOISE = 0.01
SEED = 20261215


HERE = Path(__file__).resolve().parent


def make(out: Path = HERE) -> list[Path]:
    mat = hmicro.HModel(**TRUE)
    rng = np.random.default_rng(SEED)
    paths = []
    for p0 in (100e3, 200e3, 400e3):
        res = hmicro.lab.drained_biaxial(mat, p0=p0, axial_strain=0.06, steps=60)
        lt = hmicro.LabTest.from_result(res, names=["axial_strain", "q", "volumetric_strain"])
        for q in ("q", "volumetric_strain"):
            d = lt.data[q]
            noise = NOISE*np.max(np.abs(d))*rng.standard_normal(len(d))
            noise[0] = 0.0                   # the initial state is known exactly
            lt.data[q] = d + noise
        p = out / f"db{int(p0/1e3)}.csv"
        lt.to_csv(p, units={"axial_strain": "%", "q": "kPa", "volumetric_strain": "%"},
                  digits=4, comment="synthetic: made by examples/fit_data/make_fit_data.py "
                  "(H-model kn=2e6 kt=7e5 phi_g=24 alpha0=47 rg=1e-3 ndir=36; 1 % noise)")
        paths.append(p)
    return paths


if __name__ == "__main__":
    for p in make():
        print(f"wrote {p}")
