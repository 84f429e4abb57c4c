"""Soak test of the UMAT contract (outside CI): a million UMAT calls on random materials and
random paths, as a careless host would make them.

Each child process drives random points (PROPS drawn within and outside the valid ranges,
both models) along random strain paths with host-style cutbacks (a refused increment is
halved and retried), sometimes corrupting STATEV, sometimes passing NaN strain. Every call is
checked: a refusal leaves STRESS and STATEV bit for bit as they came in; an accepted call is
finite; the H-model never returns a tensile principal stress beyond round-off, and (every
tenth accepted call) its closed hexagons satisfy Eq. 14. Children run
in separate processes so that a crash would be counted, not fatal.

    python benchmarks/soak.py [--calls 1000000] [--procs 2] [--seed 1]

Prints calls, accepted, refused (recoverable / fatal), NaN results, broken refusals, tension
and crashes, and the calls per second.
"""
from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import subprocess
import sys
import time


CHILD = r'''
import json, sys
import numpy as np
from hmicro import _kernel
seed, ncalls = int(sys.argv[1]), int(sys.argv[2])
rng = np.random.default_rng(seed)
c = dict(calls=0, accepted=0, recoverable=0, fatal=0, nan=0, changed=0, tension=0, eq14=0,
         eq14_checked=0)
REC = set(range(10, 20))

def hm_props():
    p = np.array([1.0, 10**rng.uniform(4, 9), 10**rng.uniform(3, 9), rng.uniform(5, 85),
                  rng.uniform(25, 70), 10**rng.uniform(-4, -2.3), float(rng.integers(4, 60)),
                  10**rng.uniform(3, 6), rng.choice([0.0, 1e-3, 1e-2]), rng.choice([0.0, 1e-2])])
    return p

def md_props():
    return np.array([2.0, 10**rng.uniform(4, 8), 10**rng.uniform(3, 8), rng.uniform(5, 45),
                     rng.choice([0.0, 30.0]), rng.uniform(1, 100), rng.uniform(0, 10),
                     float(rng.choice([7, 13, 19])), 10**rng.uniform(3, 6), 0.0, 0.0])

JUNK = [np.nan, np.inf, -np.inf, 0.0, -1.0, 1e300, 5e-324, 1e-300]
while c["calls"] < ncalls:
    md = rng.random() < 0.2
    props = md_props() if md else hm_props()
    if rng.random() < 0.2:
        props[rng.integers(0, len(props))] = rng.choice(JUNK + [rng.normal()*1e3])
    ntens, ndi, nshr = (6, 3, 3) if md else (4, 3, 1)
    ndir = int(props[7] if md else props[6]) if np.isfinite(props[7 if md else 6]) else 4
    ndir = max(1, min(ndir, 720))
    nst = (18 + 4*ndir) if md else (7 + 5*ndir)
    stress, statev = np.zeros(ntens), np.zeros(nst + int(rng.integers(0, 3)))
    queue = [(np.zeros(ntens), 0)]
    for _ in range(int(rng.integers(1, 5))):
        d = rng.uniform(-1, 1, ntens)
        if not md:
            d[2] = 0.0
        d *= 10**rng.uniform(-6, -1.3)/max(np.max(np.abs(d)), 1e-300)
        queue += [(d, 0)]*int(rng.integers(1, 40))
    while queue and c["calls"] < ncalls:
        d, cut = queue.pop(0)
        if rng.random() < 0.01:
            d = np.full(ntens, np.nan)
        st_in = statev.copy()
        if rng.random() < 0.02 and statev[0] == 1.0:  # (extra entries past nst too: left as is)
            st_in[rng.integers(3, len(st_in))] = rng.choice(JUNK + [rng.normal()])
        s, stv = stress.copy(), st_in.copy()
        dd, nsub, status, info = _kernel.hm_update(s, stv, d, props, ndi, nshr)
        c["calls"] += 1
        if status != 0:
            if not (np.array_equal(s.view(np.uint64), stress.view(np.uint64)) and
                    np.array_equal(stv.view(np.uint64), st_in.view(np.uint64))):
                c["changed"] += 1
            if status in REC:
                c["recoverable"] += 1
                if np.all(np.isfinite(d)) and cut < 8:
                    queue[:0] = [(d/2, cut + 1), (d/2, cut + 1)]
                    continue
                break                   # 8 cutbacks of one increment: the host gives up
            c["fatal"] += 1
            break
        c["accepted"] += 1
        if not (np.all(np.isfinite(s)) and np.all(np.isfinite(stv[:nst])) and
                np.all(np.isfinite(dd))):
            c["nan"] += 1
        if not md:
            m = np.array([[s[0], s[3]], [s[3], s[1]]])
            t = max(np.linalg.eigvalsh(m).max(), s[2])
            if t > 1e-7*np.abs(s).max() + 1e-9:
                c["tension"] += 1
            if c["accepted"] % 10 == 0:
                # Eq. 14 on every closed hexagon: N2 = N1 cos(alpha) + T1 sin(alpha)
                th, al, n1, t1, n2, d1, d2, reg, e, fst = _kernel.hm_fabric(props, stv, ndir)
                closed = (n1 > 0) & (n2 > 0)
                r = np.abs(n2 - n1*np.cos(al) - t1*np.sin(al))[closed]
                tol = 1e-9*max(n1.max(), 1e-300) + 1e-12*(props[1] + props[2])*2*props[5]
                c["eq14_checked"] += 1
                if r.size and r.max() > tol:
                    c["eq14"] += 1
        stress, statev = s, stv
print(json.dumps(c))
'''


def child(args):
    seed, n = args
    res = subprocess.run([sys.executable, "-c", CHILD, str(seed), str(n)], capture_output=True,
                         text=True)
    if res.returncode != 0:
        return {"crash": 1, "returncode": res.returncode, "stderr": res.stderr[-400:]}
    return json.loads(res.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=1_000_000)
    ap.add_argument("--procs", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--chunk", type=int, default=50_000)
    a = ap.parse_args()
    jobs = [(a.seed*100_000 + i, min(a.chunk, a.calls - i*a.chunk))
            for i in range((a.calls + a.chunk - 1)//a.chunk)]
    t0 = time.perf_counter()
    with mp.Pool(a.procs) as pool:
        out = pool.map(child, jobs)
    dt = time.perf_counter() - t0
    tot = {}
    for r in out:
        for k, v in r.items():
            if isinstance(v, int):
                tot[k] = tot.get(k, 0) + v
        if "stderr" in r:
            print("child crashed:", r["returncode"], r["stderr"])
    tot.setdefault("crash", 0)
    print(f"{tot.get('calls', 0)} calls in {dt:.1f} s ({tot.get('calls', 0)/dt:.0f} per s, "
          f"{a.procs} processes)")
    print(f"  accepted {tot.get('accepted', 0)}, refused {tot.get('recoverable', 0)} recoverable "
          f"+ {tot.get('fatal', 0)} fatal")
    print(f"  NaN/Inf on success {tot.get('nan', 0)}, state or stress changed on refusal "
          f"{tot.get('changed', 0)}, H-model tension {tot.get('tension', 0)}, "
          f"Eq. 14 violated {tot.get('eq14', 0)} of {tot.get('eq14_checked', 0)} checked, "
          f"crashes {tot['crash']}")


if __name__ == "__main__":
    main()
