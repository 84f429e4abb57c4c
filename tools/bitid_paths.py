#!/usr/bin/env python3
"""Record stress, STATEV and DDSDDE along a few Table-2 paths, to compare two builds bit for bit.

A kernel change that must not alter the results (a speed-up, a rule that never binds with
Table 2's parameters) is checked by saving on the old build and comparing on the new one:

    python tools/bitid_paths.py save before.npz     # on the old build
    python tools/bitid_paths.py cmp before.npz      # on the new build: "ALL BIT-IDENTICAL"
    python tools/bitid_paths.py --md save md.npz    # the microdirectional paths (paths_md)

Paths: drained compression and extension (NDIR 90 and 36, increments 1e-4 and 2e-3), the same
through sub-increments (DE_SUB = 2e-5: the scalar hexagon solve), cyclic shear, strain-controlled
extension, an anisotropic initial stress and NTENS = 6.
With --md, the microdirectional model's paths instead (paths_md). With --renew, the same H-model
paths with hexagon renewal on (LAMBDA_H = 10, ALPHA_BIRTH = 51, docs/critical_state.md), plus
four with births from a void ratio (ALPHA_BIRTH = 0: RENEW_RULE 0, 1, 3 and 5); cmp then also
prints, per path, the
largest difference relative to the largest magnitude of its column (stress, STATEV entry,
DDSDDE entry), for changes that are meant to move results by round-off only. A path that
the reference file does not hold (saved before it was added) is listed and not compared.
"""
import sys

import numpy as np

import hmicro


def _row(stress, statev, ddsdde):
    return np.concatenate([stress, statev, np.asarray(ddsdde).ravel()])


def run_path(mat, incs, stress0=None, ntens=4, p0=200e3):
    """Strain-controlled increments from p0 (or from stress0); one row per call."""
    if stress0 is None:
        pt = hmicro.MaterialPoint(mat, p0=p0, ntens=ntens)
    else:
        pt = hmicro.MaterialPoint(mat, stress=stress0, ntens=ntens)
    out = [_row(pt.stress, pt.statev, pt.ddsdde)]
    for d in incs:
        pt.update(np.asarray(d, float))
        out.append(_row(pt.stress, pt.statev, pt.ddsdde))
    return np.array(out)


def drained(mat, de, n, p0=200e3, ntens=4):
    """Axial increments de at a lateral stress held at -p0 (Newton on the 22 strain)."""
    pt = hmicro.MaterialPoint(mat, p0=p0, ntens=ntens)
    d2 = 0.0
    out = []
    for _ in range(n):
        for _it in range(40):
            deps = np.zeros(ntens)
            deps[0] = de
            deps[1] = d2
            stress, dd, st = pt.trial(deps)
            r = stress[1] + p0
            if abs(r) <= 1e-11*p0:
                break
            d2 -= r/dd[1, 1]
        pt.set_state(stress, st, pt.strain + deps, dd)
        out.append(_row(stress, st, dd))
    return np.array(out)


def paths(renew=False):
    kw = dict(lambda_h=10.0, alpha_birth=51.0) if renew else {}
    t2 = hmicro.HModel.paper_table2(**kw)
    t36 = hmicro.HModel.paper_table2(ndir=36, **kw)
    tsub = hmicro.HModel.paper_table2(ndir=36, de_sub=2e-5, **kw)
    cyc = [[-1e-4, 2e-5, 0, 1.5e-4]]*40 + [[5e-5, -1e-5, 0, -1e-4]]*60 + [[1e-4, 1e-4, 0, 0]]*30
    extra = {}
    if renew:
        extra["drained_comp_void_rule"] = drained(
            hmicro.HModel.paper_table2(lambda_h=10.0, alpha_birth=0.0), -1e-3, 100)
        extra["drained_comp_packing"] = drained(
            hmicro.HModel.paper_table2(lambda_h=10.0, alpha_birth=0.0, renew_rule=1), -1e-3, 100)
        extra["drained_comp_packing_open_loss"] = drained(
            hmicro.HModel.paper_table2(lambda_h=10.0, alpha_birth=0.0, renew_rule=3), -1e-3, 100)
        extra["drained_comp_packing_loaded"] = drained(
            hmicro.HModel.paper_table2(lambda_h=10.0, alpha_birth=0.0, renew_rule=5), -1e-3, 100)
    return extra | {
        "drained_comp": drained(t2, -1e-4, 400),
        "drained_ext": drained(t2, 1e-4, 300),
        "drained_comp_big": drained(t36, -2e-3, 30),
        "sub_comp": drained(tsub, -1e-4, 200),
        "sub_ext": drained(tsub, 1e-4, 200),
        "shear_cyc": run_path(t36, cyc),
        "shear_cyc_sub": run_path(tsub, cyc),
        "ext_strain": run_path(t36, [[1e-4, 0, 0, 0]]*300),
        "aniso": run_path(hmicro.HModel.paper_table2(ndir=36, alpha0=52, **kw),
                          [[-1e-4, 5e-5, 0, 2e-5]]*100, stress0=[-225e3, -180e3, -202.5e3, 10e3]),
        "ntens6": run_path(t36, [[-1e-4, 3e-5, 0, 1e-5, 0, 0]]*100, ntens=6),
    }


def paths_md():
    """Microdirectional paths: triaxial-like compression through the appearance of the
    extinction cone (NDIR 151, THETA_E 32, increments 1e-4: one sub-increment), the same with
    ten sub-increments (1e-3) and without the cone, NDIR 43 and 295, extension to open
    contacts, cyclic shear with reversals (sliding and re-sticking), an anisotropic initial
    stress, NTENS = 4 and a cone that is wider than some cells (THETA_E 5)."""
    md = hmicro.MicroDirectional.paper_table1
    comp = [[-1e-4, 4e-5, 4e-5, 0, 0, 0]]*200
    comp_big = [[-1e-3, 4e-4, 4e-4, 0, 0, 0]]*30
    ext = [[1e-4, -3e-5, -3e-5, 0, 0, 0]]*150
    cyc = ([[-1e-4, 2e-5, 3e-5, 1.5e-4, -5e-5, 2e-5]]*40 + [[5e-5, -1e-5, 0, -1e-4, 4e-5, 0]]*60
           + [[1e-4, 1e-4, -5e-5, 0, 0, 3e-5]]*30)
    return {
        "md_comp151": run_path(md(), comp, ntens=6, p0=109e3),
        "md_comp151_sub": run_path(md(), comp_big, ntens=6, p0=109e3),
        "md_comp151_nocone": run_path(md(theta_e=0.0), comp_big, ntens=6, p0=109e3),
        "md_comp43": run_path(md(ndir=43), comp, ntens=6, p0=109e3),
        "md_comp295_sub": run_path(md(ndir=295), comp_big[:15], ntens=6, p0=109e3),
        "md_ext43": run_path(md(ndir=43), ext, ntens=6, p0=109e3),
        "md_cyc43": run_path(md(ndir=43, theta_e=40.0), cyc, ntens=6, p0=109e3),
        "md_cyc43_sub": run_path(md(ndir=43, de_sub=2e-5), cyc, ntens=6, p0=109e3),
        "md_aniso": run_path(md(ndir=43), comp[:100], ntens=6,
                             stress0=[-120e3, -100e3, -110e3, 5e3, -3e3, 2e3]),
        "md_ntens4": run_path(md(ndir=43), [[-1e-4, 3e-5, 3e-5, 1e-5]]*100, ntens=4, p0=109e3),
        "md_narrow": run_path(md(ndir=151, theta_e=5.0), comp_big[:20], ntens=6, p0=109e3),
    }


def _groups(ncols):
    """Column groups of an H-model row: stress, each STATEV header entry, each STATEV block
    (all its hexagons, every cohort), DDSDDE."""
    for ntens in (4, 6):
        nstatv = ncols - ntens - ntens*ntens
        for nblock in (6, 5):
            per = 18 if nblock == 6 else 5
            if nstatv > 7 and (nstatv - 7) % per == 0:
                nh = (nstatv - 7)//nblock
                g = {"stress": slice(0, ntens)}
                for i in range(7):
                    g[f"STATEV {i + 1}"] = slice(ntens + i, ntens + i + 1)
                for b, stem in enumerate(("COSA", "SINA", "T1", "L1", "L2", "W")[:nblock]):
                    g[stem] = slice(ntens + 7 + b*nh, ntens + 7 + (b + 1)*nh)
                g["DDSDDE"] = slice(ntens + nstatv, ncols)
                return g
    return {"all": slice(0, ncols)}


def relative_differences(a, v):
    """Largest difference of each column group, relative to the group's largest magnitude
    along the path (only the groups that differ)."""
    out = {}
    for name, sl in _groups(a.shape[1]).items():
        d = np.max(np.abs(a[:, sl] - v[:, sl]))
        if d > 0:
            out[name] = d/max(np.max(np.abs(a[:, sl])), np.finfo(float).tiny)
    return out


def main(argv):
    md = "--md" in argv
    renew = "--renew" in argv
    argv = [a for a in argv if a not in ("--md", "--renew")]
    if len(argv) != 3 or argv[1] not in ("save", "cmp") or (md and renew):
        print("usage: bitid_paths.py [--md | --renew] save|cmp FILE.npz", file=sys.stderr)
        return 2
    mode, fn = argv[1], argv[2]
    r = paths_md() if md else paths(renew)
    if mode == "save":
        np.savez(fn, **r)
        print(f"saved {len(r)} paths to {fn}")
        return 0
    ref = np.load(fn)
    same_all = True
    for k, v in r.items():
        if k not in ref:
            # a path added after the reference was saved (e.g. a new RENEW_RULE)
            print(f"{k:18s} {v.shape} not in {fn}: not compared")
            continue
        a = ref[k]
        same = a.shape == v.shape and np.array_equal(a.view(np.uint64), v.view(np.uint64))
        same_all &= same
        extra = ""
        if not same and a.shape == v.shape:
            rel = ", ".join(f"{g} {x:.2g}" for g, x in relative_differences(a, v).items())
            extra = f"  max |diff| {np.max(np.abs(a - v)):.3g}; relative: {rel}"
        print(f"{k:18s} {v.shape} bit-identical: {same}{extra}")
    print("ALL BIT-IDENTICAL" if same_all else "DIFFERENCES")
    return 0 if same_all else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
