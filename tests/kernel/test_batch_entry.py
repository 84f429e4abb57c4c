"""The C batch entry hmicro_update_batch updates every point exactly as one hmicro_update call
would: bit for bit, refusals included (status per point, that point's stress and state left
as they came), for both models and many points (the size at which a host would use it)."""
import numpy as np
import pytest

import hmicro
from conftest import drained_biaxial_states, loaded_point, load_testing_module

_testing = load_testing_module()


def _compare(stress, statev, dstran, props):
    """hm_testing:batch_compare: the batch's and the single calls' results (b*, s*); and
    hmicro_update_batch_info held to both on the way: its stress, STATEV, DDSDDE and status
    those of the batch, its nsub and info (the message details) those of the single calls,
    bit for bit, at every point."""
    *out, bad = _testing.hm_batch_compare(stress, statev, dstran, props)
    assert bad == 0, f"hmicro_update_batch_info differs at point {bad - 1}"
    return out


def points(mat, ntens, npt, rng):
    """npt copies of a loaded point with different increments, a few of them refused."""
    if ntens == 4:
        p = loaded_point(mat, axial_strain=0.005, steps=20)
        scale = 1e-4
    else:
        p = hmicro.MaterialPoint(mat, ntens=6)
        for _ in range(5):
            p.update(np.array([-1e-3, 4e-4, 4e-4, 0, 0, 0]))
        scale = 1e-4
    stress = np.repeat(p.stress[:, None], npt, axis=1)
    statev = np.repeat(p.statev[:, None], npt, axis=1)
    dstran = scale*rng.uniform(-1, 1, (ntens, npt))
    if ntens == 4:
        dstran[2] = 0.0              # plane strain
    dstran[:, 3] = np.nan            # refused: not finite
    dstran[:, 7] = 1.0               # refused: above DE_MAX
    statev[8, 11] = np.nan           # refused: corrupt state
    return (np.asfortranarray(stress), np.asfortranarray(statev), np.asfortranarray(dstran),
            np.ascontiguousarray(mat.props))


@pytest.mark.parametrize("model", ["hmodel", "microdir"])
def test_batch_is_bit_identical_to_single_calls(model):
    """64 points: stress, STATEV, DDSDDE and status of the batch equal those of single calls bit
    for bit; the refused points come back unchanged with a non-zero status, the others change."""
    rng = np.random.default_rng(12)
    if model == "hmodel":
        mat, ntens = hmicro.HModel.paper_table2(), 4
    else:
        mat, ntens = hmicro.MicroDirectional.paper_table1(ndir=43, theta_e=32.0), 6
    stress, statev, dstran, props = points(mat, ntens, 64, rng)
    bst, bsv, bdd, bstat, sst, ssv, sdd, sstat = _compare(stress, statev,
                                                                           dstran, props)
    assert np.array_equal(bstat, sstat)
    refused = np.flatnonzero(bstat != 0)
    assert set(refused) == {3, 7, 11}
    for b, s in ((bst, sst), (bsv, ssv), (bdd, sdd)):
        assert np.array_equal(b.view(np.uint64), s.view(np.uint64))
    assert np.array_equal(bst[:, refused].view(np.uint64), stress[:, refused].view(np.uint64))
    assert np.array_equal(bsv[:, refused].view(np.uint64), statev[:, refused].view(np.uint64))
    ok = np.flatnonzero(bstat == 0)
    assert np.all(np.any(bst[:, ok] != stress[:, ok], axis=0))


# ---- many points, each in a state of its own -------------------------------------------------

HS_INIT, HS_MODEL = 0, 1      # STATEV(1) INIT, STATEV(2) MODEL (0-based rows)


def _path_states(mat, ntens, n):
    """n different states of one loading path (stress, statev), tension positive."""
    out = []
    if mat.model == 2:
        p = hmicro.MaterialPoint(mat, ntens=ntens)
        for k in range(n):
            p.update(np.array([-4e-4, 1.5e-4, 1e-4, 2e-5*(k % 3), 0, 0])[:ntens])
            out.append((p.stress.copy(), p.statev.copy()))
        return out
    if mat.model == 0:
        p = hmicro.MaterialPoint(mat, ntens=ntens)
        for k in range(n):
            p.update(np.linspace(-1e-4, 1e-4, ntens)*(1 + k))
            out.append((p.stress.copy(), p.statev.copy()))
        return out
    for p in drained_biaxial_states(mat, 200e3, 0.004, n, ntens=ntens):
        out.append((p.stress.copy(), p.statev.copy()))
    return out


def _mixed_points(mat, ntens, npt, rng):
    """npt points: different states of a loading path, first calls (zero STATEV, from P0 or from
    a compressive stress), increments from 1e-6 to 1.5e-2 (two sub-increments at the default
    DE_SUB), and refusals of every kind a point can have on its own."""
    states = _path_states(mat, ntens, 24)
    nstatv = states[0][1].size
    stress = np.zeros((ntens, npt))
    statev = np.zeros((nstatv, npt))
    dstran = np.zeros((ntens, npt))
    plane = mat.model == 1
    for i in range(npt):
        s, sv = states[i % len(states)]
        stress[:, i] = s
        statev[:, i] = sv
        size = 10.0**rng.uniform(-6, -3)
        d = size*rng.uniform(-1, 1, ntens)
        if plane:
            d[2:] = 0.0
            d[3] = size*rng.uniform(-1, 1)     # gamma12
            if ntens == 6:
                d[4:] = 0.0
        dstran[:, i] = d
    first = [5, 17, 40]                         # first calls: STATEV zero
    statev[:, first] = 0.0
    stress[:, 5] = 0.0                          # from P0 (or zero stress)
    stress[:, [17, 40]] = 0.0                   # from a compressive stress
    stress[:3, 17] = -150e3
    stress[:3, 40] = -60e3
    big = [9, 33]                               # 1.5e-2: two sub-increments (DE_SUB 1e-2)
    dstran[:, big] *= 1.5e-2/np.max(np.abs(dstran[:, big]), axis=0)
    # refusals: point -> status (hm_status)
    dstran[1, 3] = np.nan                                   # NaN increment
    dstran[0, 7] = -2.0                                     # above DE_MAX
    statev[statev.shape[0] - 2, 11] = np.nan                # corrupt state
    statev[HS_MODEL, 21] = 7.0                              # another model's state
    refused = {3: 10, 7: 11, 11: 28, 21: 28}
    if plane and ntens == 6:
        dstran[2, 27] = 1e-4                                # out-of-plane increment
        refused[27] = 27
    if mat.model != 0:
        statev[:, 45] = 0.0                                         # first call from tension
        stress[:3, 45] = 1e3
        stress[3:, 45] = 0.0
        refused[45] = None
    return (np.asfortranarray(stress), np.asfortranarray(statev), np.asfortranarray(dstran),
            refused)


def _materials():
    return [
        ("hmodel-4", hmicro.HModel.paper_table2(), 4),
        ("hmodel-6", hmicro.HModel.paper_table2(ndir=36), 6),
        ("hmodel-renewal", hmicro.HModel.paper_table2(ndir=24, lambda_h=5.0), 4),
        ("microdir", hmicro.MicroDirectional.paper_table1(ndir=43, theta_e=32.0), 6),
        # (no extinction cone, a fixed fabric: the batch's shared direction columns without
        # the cone's, another rule)
        ("microdir-nocone", hmicro.MicroDirectional.paper_table1(ndir=73, theta_e=0.0, lam=0.0),
         6),
        ("elastic-6", hmicro.Elastic(E=50e6, nu=0.3, p0=100e3), 6),
        ("elastic-4", hmicro.Elastic(E=50e6, nu=0.3, p0=100e3), 4),
    ]


@pytest.mark.parametrize("name,mat,ntens", _materials(), ids=[m[0] for m in _materials()])
def test_batch_of_different_states_is_bit_identical(name, mat, ntens):
    """96 points, each in a state of its own (a loading path, first calls, one and two
    sub-increments, refusals of every kind): the batch gives every point the stress, STATEV,
    DDSDDE and status of its own single call, bit for bit; the refused points come back as
    they went in, with the status of their refusal, and the others are updated."""
    rng = np.random.default_rng(7)
    stress, statev, dstran, refused = _mixed_points(mat, ntens, 96, rng)
    props = np.ascontiguousarray(mat.props)
    bst, bsv, bdd, bstat, sst, ssv, sdd, sstat = _compare(stress, statev,
                                                                           dstran, props)
    assert np.array_equal(bstat, sstat)
    for b, s in ((bst, sst), (bsv, ssv), (bdd, sdd)):
        assert np.array_equal(b.view(np.uint64), s.view(np.uint64))
    bad = np.flatnonzero(bstat != 0)
    assert set(bad) == set(refused)
    for i, code in refused.items():
        if code is not None:
            assert bstat[i] == code, (i, bstat[i])
    assert np.array_equal(bst[:, bad].view(np.uint64), stress[:, bad].view(np.uint64))
    assert np.array_equal(bsv[:, bad].view(np.uint64), statev[:, bad].view(np.uint64))
    ok = np.flatnonzero(bstat == 0)
    assert ok.size >= 90
    changed = np.any(bsv[:, ok] != statev[:, ok], axis=0) | np.any(bst[:, ok] != stress[:, ok],
                                                                      axis=0)
    assert np.all(changed)                                       # every good point updated



@pytest.mark.parametrize("ndir,ntens", [(90, 4), (36, 6)])
def test_core_floor_is_the_update_of_single_calls(ndir, ntens):
    """The floor of benchmarks/bench_batch.py (hm_testing:core_points, the H-model's update
    alone on each point: no checks, no conversions) does the very work of single calls: on 48
    points in states of their own, with increments of one sub-increment and of two, its STATEV,
    in-plane stress and in-plane tangent are those of hmicro_update bit for bit."""
    rng = np.random.default_rng(11)
    mat = hmicro.HModel.paper_table2(ndir=ndir)
    states = _path_states(mat, ntens, 24)
    npt = 48
    stress = np.asfortranarray(np.stack([states[i % 24][0] for i in range(npt)], 1))
    statev = np.asfortranarray(np.stack([states[i % 24][1] for i in range(npt)], 1))
    dstran = np.zeros((ntens, npt))
    size = 10.0**rng.uniform(-6, -3, npt)
    dstran[0] = size*rng.uniform(-1, 1, npt)
    dstran[1] = size*rng.uniform(-1, 1, npt)
    dstran[3] = size*rng.uniform(-1, 1, npt)
    dstran[:, [4, 30]] *= 1.5e-2/np.max(np.abs(dstran[:, [4, 30]]), axis=0)  # two sub-steps
    dstran = np.asfortranarray(dstran)
    props = np.ascontiguousarray(mat.props)
    *_, sst, ssv, sdd, sstat = _compare(stress, statev, dstran, props)
    assert np.all(sstat == 0)
    assert np.all(ssv[6, [4, 30]] == 2.0)                # HS_NSUB: the two-sub-step points
    csv = statev.copy(order="F")
    sig, dd, status = _testing.hm_core_points(props, csv, dstran)
    assert status == 0
    plane = [0, 1, 3]
    assert np.array_equal(csv.view(np.uint64), ssv.view(np.uint64))
    assert np.array_equal((-sig).view(np.uint64),
                          np.ascontiguousarray(sst[plane]).view(np.uint64))
    assert np.array_equal(dd.view(np.uint64),
                          np.ascontiguousarray(sdd[plane][:, plane]).view(np.uint64))
    assert np.any(csv != statev, axis=0).all()
    # renewal is not covered by the floor: refused with -1, the states untouched
    ren = hmicro.HModel.paper_table2(ndir=24, lambda_h=5.0)
    sv0 = np.asfortranarray(np.zeros((ren.nstatv, 2)))
    *_, status = _testing.hm_core_points(np.ascontiguousarray(ren.props), sv0,
                                         np.asfortranarray(np.zeros((4, 2))))
    assert status == -1 and not sv0.any()


def test_microdir_batch_whose_first_points_are_refused():
    """The microdirectional batch fills its direction columns at the first point that reaches
    the update and keeps them: with the first points refused before the update (a NaN
    increment, one above DE_MAX, a corrupt state) and the next one a first call, every point
    is still bit-identical to its single call."""
    rng = np.random.default_rng(21)
    mat = hmicro.MicroDirectional.paper_table1(ndir=43, theta_e=32.0)
    stress, statev, dstran, _ = _mixed_points(mat, 6, 48, rng)
    dstran[1, 0] = np.nan
    dstran[0, 1] = -2.0
    statev[statev.shape[0] - 2, 2] = np.nan
    statev[:, 3] = 0.0                  # a first call, from P0
    stress[:, 3] = 0.0
    dstran[:, 3] = dstran[:, 4]
    props = np.ascontiguousarray(mat.props)
    bst, bsv, bdd, bstat, sst, ssv, sdd, sstat = _compare(stress, statev,
                                                                           dstran, props)
    assert list(bstat[:4]) == [10, 11, 28, 0]
    assert np.array_equal(bstat, sstat)
    for b, s in ((bst, sst), (bsv, ssv), (bdd, sdd)):
        assert np.array_equal(b.view(np.uint64), s.view(np.uint64))

def test_batch_refused_as_a_whole():
    """What all points share is checked once: PROPS out of range, or a stress layout the
    kernel does not take, refuses every point with the status of its single call, each
    left as it came in."""
    rng = np.random.default_rng(3)
    mat = hmicro.HModel.paper_table2(ndir=24)
    stress, statev, dstran, _ = _mixed_points(mat, 4, 48, rng)
    props = np.ascontiguousarray(mat.props).copy()
    props[1] = -1.0                                  # KN <= 0
    bst, bsv, bdd, bstat, sst, ssv, sdd, sstat = _compare(stress, statev,
                                                                           dstran, props)
    assert np.all(bstat == 22) and np.array_equal(bstat, sstat)
    assert np.array_equal(bst, stress) and np.array_equal(bsv, statev, equal_nan=True)
    assert np.array_equal(bdd, sdd)
    five = np.asfortranarray(np.zeros((5, 48)))     # NTENS = 5: no layout the kernel takes
    out = _compare(five, statev, five, np.ascontiguousarray(mat.props))
    assert np.all(out[3] == 24) and np.array_equal(out[3], out[7])
    assert np.array_equal(out[2], out[6])


def test_python_update_batch_equals_single_updates():
    """hmicro.kernel.api.update_batch (one kernel call for an (npt, ...) array set) updates
    every row in place exactly as api.update does point by point; the tangents come back as
    ddsdde[i] = DDSDDE of point i."""
    from hmicro.kernel import api
    rng = np.random.default_rng(5)
    mat = hmicro.HModel.paper_table2()
    stress, statev, dstran, refused = _mixed_points(mat, 4, 70, rng)
    props = np.ascontiguousarray(mat.props)
    s_b = stress.T.copy()             # (npt, ntens), C order: a point a row
    v_b = statev.T.copy()
    dd_b, st_b = api.update_batch(props, s_b, v_b, dstran.T)
    for i in range(stress.shape[1]):
        s1 = stress[:, i].copy()
        v1 = statev[:, i].copy()
        dd1, _, st1, _ = api.update(s1, v1, dstran[:, i].copy(), props, 3, 1)
        assert st1 == st_b[i]
        assert np.array_equal(s1.view(np.uint64), s_b[i].view(np.uint64))
        assert np.array_equal(v1.view(np.uint64), v_b[i].view(np.uint64))
        assert np.array_equal(np.asarray(dd1).view(np.uint64), dd_b[i].view(np.uint64))
    assert set(np.flatnonzero(st_b)) == set(refused)
    with pytest.raises(ValueError, match="in place"):
        api.update_batch(props, np.asfortranarray(s_b), v_b, dstran.T)   # not C-contiguous
    ro = np.empty((s_b.shape[0], 4, 4))
    ro.flags.writeable = False
    with pytest.raises(ValueError, match="writeable"):
        api.update_batch(props, s_b, v_b, dstran.T, ro)                  # ddsdde read-only
    # output arrays over each other's memory are refused by name, the arrays untouched
    npt, nv = v_b.shape
    big = np.zeros(4*npt + nv*npt)
    big[:4*npt] = s_b.ravel()
    before = big.copy()
    with pytest.raises(ValueError, match="statev and stress share memory"):
        api.update_batch(props, big[:4*npt].reshape(npt, 4),
                         big[2*npt:2*npt + nv*npt].reshape(npt, nv), dstran.T)
    assert np.array_equal(big, before)
