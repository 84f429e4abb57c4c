"""Hexagon renewal (LAMBDA_H > 0, beyond the paper, docs/critical_state.md): the kernel's
guarantees with renewal on, and what the renewal law does."""
import numpy as np
import pytest

import hmicro
from hmicro import _kernel, lab
from hmicro.kernel import api as K
from conftest import assert_tangent, rot_voigt_strain, rot_voigt_stress



def renewal(**kw):
    args = dict(ndir=36, lambda_h=10.0, alpha_birth=51.0)
    args.update(kw)
    return hmicro.HModel.paper_table2(**args)


def loaded(mat, steps=40, d=(-1e-3, 6e-4, 0.0, 1e-4)):
    """A point after `steps` increments d: post-peak, births in the contractive directions,
    cohorts thinned in the dilative ones."""
    point = hmicro.MaterialPoint(mat, p0=200e3)
    for _ in range(steps):
        point.update(np.array(d))
    return point


def test_off_is_the_paper_model():
    """lambda_h = alpha_birth = 0 gives the paper model's 10 PROPS and 7 + 5 NDIR STATEV; a
    12-entry PROPS with LAMBDA_H = 0 gives bit-identical stress and state."""
    mat = hmicro.HModel.paper_table2(ndir=36)
    assert len(mat.props) == 10 and mat.nstatv == 7 + 5*36
    p12 = np.concatenate([mat.props, [0.0, 0.0]])
    assert K.nstatv_for(p12) == mat.nstatv
    d = np.array([-1e-3, 6e-4, 0.0, 1e-4])
    out = []
    for props in (mat.props, p12):
        s = np.zeros(4)
        s[:3] = -200e3
        stv = np.zeros(mat.nstatv)
        for _ in range(30):
            _, _, status, _ = _kernel.hm_update(s, stv, d, props, 3, 1)
            assert status == 0
        out.append((s.copy(), stv.copy()))
    assert np.array_equal(out[0][0], out[1][0]) and np.array_equal(out[0][1], out[1][1])


def test_layout_and_names():
    """NSTATV = 7 + 18 NDIR with renewal; the names come from the kernel, cohort by cohort."""
    mat = renewal()
    assert mat.nstatv == 7 + 18*36 and mat.ncoh == 3
    names = mat.statev_names
    assert names[7] == "COSA_1_001" and names[7 + 36] == "COSA_2_001"
    assert names[7 + 5*108] == "W_1_001" and names[-1] == "W_3_036"
    assert mat.prop_names[-3:] == ["LAMBDA_H", "ALPHA_BIRTH", "RENEW_RULE"]


def test_weights_follow_the_law():
    """Along a fixed strain path the total weight of each direction is exp(LAMBDA_H eps_nn)
    (births and losses integrated exactly), to round-off, whatever the increments."""
    mat = renewal()
    d = np.array([-1e-3, 6e-4, 0.0, 1e-4])
    n = 20
    point = loaded(mat, n, d)
    th = np.pi*np.arange(36)/36
    en = -(np.cos(th)**2*d[0] + np.sin(th)**2*d[1] + np.sin(th)*np.cos(th)*d[3])  # compression > 0
    w = point.statev[mat.layout.block("W")].reshape(3, 36).sum(axis=0)
    np.testing.assert_allclose(w, np.exp(10.0*n*en), rtol=1e-12)


@pytest.mark.parametrize("steps, deps", [
    (5, [-1e-4, 4e-5, 0, 2e-5]),             # pre-peak, with shear
    (40, [-1e-4, 6e-5, 0, 0]),               # post-peak, renewed cohorts carrying force
    (40, [5e-5, -2e-5, 0, 1e-5]),            # unloading after the births
])
def test_tangent_with_renewal(steps, deps):
    """DDSDDE (with the weight sensitivities) equals a central finite difference of the
    update, h = 1e-8, to 1e-6 relative."""
    point = loaded(renewal(), steps)
    renewed = point.statev[point.material.layout.block("W", cohort=2)]
    assert np.count_nonzero(renewed) > 0, "no renewed cohort"
    assert_tangent(point, np.array(deps, dtype=float), rtol=1e-6)


def test_tangent_with_renewal_through_sub_increments():
    """The same through several sub-increments (DE_SUB = 2e-4, an increment of 1.2e-3)."""
    mat = renewal(de_sub=2e-4)
    point = loaded(mat, 40)
    deps = np.array([-1.2e-3, 5e-4, 0, 3e-4])
    assert_tangent(point, deps, rtol=1e-6)
    point.update(deps)
    assert point.nsub > 1


@pytest.mark.parametrize("kw", [{}, dict(alpha_birth=0.0, renew_rule=1), dict(renew_rule=2),
                                dict(alpha_birth=0.0, renew_rule=5)])
def test_rotation_by_a_grid_angle_is_exact(kw):
    """Rotating the frame by k pi/ndir permutes the hexagons and their cohorts: the stress is
    the rotated stress to round-off (every RENEW_RULE)."""
    mat = renewal(**kw)
    d = np.array([-1e-3, 6e-4, 0.0, 1e-4])
    beta = 7*np.pi/36
    a = loaded(mat, 40, d)
    b = loaded(mat, 40, rot_voigt_strain(d, beta))
    np.testing.assert_allclose(rot_voigt_stress(a.stress, beta), b.stress, rtol=0,
                               atol=1e-9*np.max(np.abs(a.stress)))


def test_increment_size():
    """Along a 4 % path, increments of 1e-3 and 1e-4 give stresses within 2 %: the weights are
    exact, the merge of the births into the renewed cohort is first order in the increment
    (docs/critical_state.md#cohorts)."""
    mat = renewal()
    d = np.array([-1e-3, 7e-4, 0, 1e-4])
    a = hmicro.MaterialPoint(mat, p0=200e3)
    b = hmicro.MaterialPoint(mat, p0=200e3)
    worst = 0.0
    for _ in range(40):
        a.update(d)
        for _ in range(10):
            b.update(d/10)
        worst = max(worst, np.max(np.abs(a.stress - b.stress))/np.max(np.abs(b.stress)))
    assert worst <= 2e-2, f"worst relative difference {worst:.2e}"


def _call(props, stress, statev, d):
    s, stv = stress.copy(), statev.copy()
    _, _, status, info = _kernel.hm_update(s, stv, d, props, 3, 1)
    return s, stv, status, info


@pytest.mark.parametrize("index, value, word", [
    (10, -1.0, "LAMBDA_H"), (10, 2000.0, "LAMBDA_H"), (10, np.nan, "LAMBDA_H"),
    (11, 90.0, "ALPHA_BIRTH"), (11, -5.0, "ALPHA_BIRTH"), (11, np.inf, "ALPHA_BIRTH"),
])
def test_bad_renewal_constants_are_refused(index, value, word):
    """An out-of-range LAMBDA_H or ALPHA_BIRTH is refused with a message naming it and its
    range; STRESS and STATEV are left as they came."""
    mat = renewal()
    props = mat.props.copy()
    props[index] = value
    stress = np.array([-2e5, -2e5, -2e5, 0.0])
    statev = np.zeros(mat.nstatv)
    s, stv, status, info = _call(props, stress, statev, np.array([-1e-4, 0, 0, 0]))
    assert status != 0
    assert np.array_equal(s, stress) and np.array_equal(stv, statev)
    msg = K.message(status, info, props)
    assert word in msg and "range" in msg, msg


@pytest.mark.parametrize("block, value", [("W_2", -1.0), ("W_1", np.nan), ("W_3", np.inf),
                                          ("ALLW", 0.0), ("SINA_2", -0.5), ("L1_3", 0.0)])
def test_corrupt_cohort_state_is_refused(block, value):
    """A corrupt cohort (negative, NaN or infinite weight, a direction without hexagons, a bad
    angle or length in a renewed cohort) is refused, STRESS and STATEV untouched."""
    mat = renewal()
    point = loaded(mat, 20)
    names = mat.statev_names
    statev = point.statev.copy()
    if block == "ALLW":
        for c in (1, 2, 3):
            statev[names.index(f"W_{c}_005")] = 0.0
    else:
        statev[names.index(f"{block}_005")] = value
    stress = point.stress.copy()
    s, stv, status, info = _call(mat.props, stress, statev, np.array([-1e-4, 0, 0, 0]))
    assert status != 0 and K.status_info(status)[0] == "STATE"
    assert np.array_equal(s, stress) and np.array_equal(stv, statev, equal_nan=True)


def test_reentrant():
    """Calls share no state: a trial does not change the point, and two points updated in
    turn give what each gives alone."""
    mat = renewal()
    d = np.array([-1e-3, 6e-4, 0.0, 1e-4])
    a = loaded(mat, 30, d)
    before = a.statev.copy()
    s1, _, _ = a.trial(d)
    s2, _, _ = a.trial(d)
    assert np.array_equal(s1, s2) and np.array_equal(a.statev, before)
    x = hmicro.MaterialPoint(mat, p0=200e3)
    y = hmicro.MaterialPoint(renewal(alpha_birth=0.0), p0=100e3)
    for _ in range(30):
        x.update(d)
        y.update(d)
    assert np.array_equal(x.stress, loaded(mat, 30, d).stress)


def _drained(alpha_birth, p0):
    m = renewal(alpha_birth=alpha_birth, p0=p0)
    r = lab.drained_biaxial(m, p0=p0, axial_strain=0.4, steps=400)
    ea, ev = np.abs(r.data["axial_strain"]), r.data["volumetric_strain"]
    i30 = np.argmin(np.abs(ea - 0.3))
    eta = r.data["q"]/r.data["p"]
    return eta, (ev[-1] - ev[i30])/(ea[-1] - ea[i30])


def test_renewal_changes_the_residual_state():
    """The paper model softens to q/p = 0.30 at 30 % (docs/hmodel.md#residual-state). Births at
    alpha_0 hold q/p near its peak but dilate for ever (deps_v/deps_1 < -0.3 over 30-40 %);
    births at 51 deg keep q/p above 0.5 with a nearly constant volume at 100 kPa
    (|deps_v/deps_1| < 0.05)."""
    eta, dv = _drained(42.8, 100e3)
    assert eta[300] > 0.9 and dv < -0.3
    eta, dv = _drained(51.0, 100e3)
    assert eta[300] > 0.5 and abs(dv) < 0.05


# --- RENEW_RULE (PROPS 13): births at the packing's void ratio (1), open hexagons lost
# first (2); docs/critical_state.md#birth-rules-tried

def _opened_then_reversed(rule, reverse=3):
    """A point after 100 increments of a dilative path (contractive directions renewed, their
    renewed cohorts partly open) and `reverse` increments of the reversed path, in which the
    renewed directions are dilative with open and closed cohorts side by side."""
    packing = rule & 1
    mat = renewal(alpha_birth=0.0 if packing else 51.0, renew_rule=rule)
    point = loaded(mat, 100, (-1e-3, 2e-3 if packing else 1.1e-3, 0.0, 1e-4))
    for _ in range(reverse):
        point.update(np.array([2e-4, -2e-4, 0.0, 0.0]))
    return point


def _mixed_dilative(point, deps):
    """Directions that are dilative under deps and hold both open and closed cohorts."""
    mat = point.material
    n = mat.ndir
    names = mat.statev_names
    blk = lambda b: point.statev[names.index(f"{b}_1_001"):][:3*n].reshape(3, n)
    w, s, l2 = blk("W"), blk("SINA"), blk("L2")
    op = (w > 0) & (0.5*l2/s >= 2.0*mat.rg)
    th = np.pi*np.arange(n)/n
    en = -(np.cos(th)**2*deps[0] + np.sin(th)**2*deps[1] + np.sin(th)*np.cos(th)*deps[3])
    return int(np.sum((en < 0) & op.any(axis=0) & ((w > 0) & ~op).any(axis=0)))


def test_renew_rule_props():
    """RENEW_RULE is PROPS 13, written only when it is not 0 (rule 0 keeps the 12 entries);
    rule 0 in a 13-entry PROPS is bit-identical to the 12-entry one."""
    mat = renewal()
    assert len(mat.props) == 12
    mat1 = renewal(alpha_birth=0.0, renew_rule=1)
    assert len(mat1.props) == 13 and mat1.props[12] == 1.0
    assert hmicro.HModel.from_props(mat1.props) == mat1
    p13 = np.concatenate([mat.props, [0.0]])
    d = np.array([-1e-3, 6e-4, 0.0, 1e-4])
    out = []
    for props in (mat.props, p13):
        s = np.array([-2e5, -2e5, -2e5, 0.0])
        stv = np.zeros(mat.nstatv)
        for _ in range(30):
            assert _kernel.hm_update(s, stv, d, props, 3, 1)[2] == 0
        out.append((s, stv))
    assert np.array_equal(out[0][0], out[1][0]) and np.array_equal(out[0][1], out[1][1])


@pytest.mark.parametrize("value, alpha_birth, lam", [
    (4.0, 0.0, 10.0), (1.5, 0.0, 10.0), (-1.0, 0.0, 10.0), (np.nan, 0.0, 10.0),
    (1.0, 51.0, 10.0), (3.0, 51.0, 10.0), (2.0, 51.0, 0.0),
    (6.0, 0.0, 10.0), (5.0, 51.0, 10.0), (7.0, 0.0, 0.0), (8.0, 0.0, 10.0)])
def test_bad_renew_rule_is_refused(value, alpha_birth, lam):
    """RENEW_RULE outside {0, 1, 2, 3, 5, 7} (the loaded births, 4, only with the packing
    rule), a packing rule (1, 3, 5, 7) with ALPHA_BIRTH > 0, or a rule without renewal
    (LAMBDA_H = 0) is refused naming RENEW_RULE and its range; STRESS and STATEV are left as
    they came."""
    props = renewal(alpha_birth=0.0, renew_rule=1).props.copy()
    props[10], props[11], props[12] = lam, alpha_birth, value
    stress = np.array([-2e5, -2e5, -2e5, 0.0])
    statev = np.zeros(7 + 18*36)
    s, stv, status, info = _call(props, stress, statev, np.array([-1e-4, 0, 0, 0]))
    assert status != 0
    assert np.array_equal(s, stress) and np.array_equal(stv, statev)
    msg = K.message(status, info, props)
    assert "RENEW_RULE" in msg and "range" in msg, msg


def test_packing_void_ratio_is_kinematic():
    """With RENEW_RULE = 1 STATEV 4 is the packing's void ratio: (1 + e0) exp(-eps_v) - 1 of
    the total strain, to round-off, whatever the births (the grains are conserved)."""
    mat = renewal(alpha_birth=0.0, renew_rule=1)
    point = hmicro.MaterialPoint(mat, p0=200e3)
    e0 = point.statev[3]
    ev = 0.0
    for d in [(-1e-3, 6e-4, 0.0, 1e-4)]*40 + [(-5e-4, 9e-4, 0.0, -2e-4)]*40:
        point.update(np.array(d))
        ev -= d[0] + d[1]          # compression positive
    assert point.statev[3] == pytest.approx((1.0 + e0)*np.exp(-ev) - 1.0, rel=1e-12)
    assert e0 == pytest.approx(0.4989, abs=1e-4)


@pytest.mark.parametrize("rule, value, refused", [(1, 1e300, True), (5, 10.5, True),
                                                   (1, -1.0, True), (1, 9.5, False),
                                                   (0, 1e300, False)])
def test_packing_void_ratio_out_of_range_is_refused(rule, value, refused):
    """The packing rules read STATEV 4 as the packing's void ratio (births at its density): a
    corrupt value above 10 (or not above -1) is refused as a corrupt state, STRESS and STATEV
    untouched and the entry named, instead of births at the bound of the birth angle. Without
    a packing rule STATEV 4 is an output and only its lower bound is checked."""
    mat = renewal(alpha_birth=0.0 if rule & 1 else 51.0, renew_rule=rule)
    point = loaded(mat, 20)
    statev = point.statev.copy()
    statev[3] = value
    stress = point.stress.copy()
    s, stv, status, info = _call(mat.props, stress, statev, np.array([-1e-4, 0, 0, 0]))
    if refused:
        assert status != 0 and K.status_info(status)[0] == "STATE"
        assert np.array_equal(s, stress) and np.array_equal(stv, statev)
        msg = K.message(status, info, mat.props)
        assert "VOID_RATIO" in msg and "<= 10" in msg, msg
    else:
        assert status == 0


@pytest.mark.parametrize("rule", [1, 2, 3, 5, 7])
def test_tangent_with_renew_rule(rule):
    """DDSDDE equals a central finite difference of the update (h = 1e-8, 1e-6 relative) with
    each RENEW_RULE, on a reversed path where the loss rule 2 acts (renewed directions now
    dilative, holding open and closed cohorts)."""
    point = _opened_then_reversed(rule)
    deps = np.array([2e-4, -2e-4, 0.0, 2e-5])
    assert _mixed_dilative(point, deps) > 0
    assert_tangent(point, deps, rtol=1e-6)


def _cohorts(point):
    """Weights (NCOH, NDIR) and which hexagons have contact 1 open (d1 = l2/(2 sin(alpha))
    >= 2 r_g, written as the kernel tests it) in the point's state."""
    mat = point.material
    n = mat.ndir
    names = mat.statev_names
    blk = lambda b: point.statev[names.index(f"{b}_1_001"):][:3*n].reshape(3, n)
    w = blk("W")
    return w, (w > 0) & (0.5*blk("L2") >= 2.0*mat.rg*blk("SINA"))


@pytest.mark.parametrize("rule", [2, 3])
def test_open_weight_that_does_not_suffice(rule):
    """Loss rule 2 where a dilative direction's loss Omega (1 - exp(LAMBDA_H deps_nn)) exceeds
    its open weight (just after the first births, whose hexagons are just touching, hence
    open): the open cohorts are lost entirely, the closed ones keep Omega exp(LAMBDA_H
    deps_nn) between them, so every direction's total weight still follows the law; and
    DDSDDE equals a central finite difference there too (h = 1e-8, 1e-6 relative)."""
    mat = renewal(alpha_birth=0.0 if rule & 1 else 51.0, renew_rule=rule)
    point = loaded(mat, 1)
    deps = np.array([6e-4, 5e-4, 0.0, 3e-4])            # dilative in every direction
    n = mat.ndir
    th = np.pi*np.arange(n)/n
    en = -(np.cos(th)**2*deps[0] + np.sin(th)**2*deps[1] + np.sin(th)*np.cos(th)*deps[3])
    w, op = _cohorts(point)
    om, wo = w.sum(axis=0), (w*op).sum(axis=0)
    lost = om*(1.0 - np.exp(mat.lambda_h*en))
    full = (wo > 0) & (wo < om) & (wo < 0.9*lost)        # open and closed, open weight short
    assert np.all(en < 0) and np.count_nonzero(full) >= 3
    assert_tangent(point, deps, rtol=1e-6)
    point.update(deps)
    w1, _ = _cohorts(point)
    np.testing.assert_allclose(w1.sum(axis=0), om*np.exp(mat.lambda_h*en), rtol=1e-12)
    assert np.all(w1[:, full][op[:, full]] == 0.0)        # the open cohorts are lost


def test_loss_rule_acts_only_where_open_and_closed_meet():
    """Rule 2 differs from rule 0 only where a dilative direction holds both open and closed
    cohorts. In drained compression that happens only briefly near the start (in the
    dilative directions the cohorts with weight are then all open): q/p moves by less than
    1e-3 and eps_v by less than 1e-5 over 40 %. On a reversed path, where the renewed
    directions turn dilative with open and closed cohorts, the stress changes."""
    a = lab.drained_biaxial(renewal(), p0=200e3, axial_strain=0.4, steps=400)
    b = lab.drained_biaxial(renewal(renew_rule=2), p0=200e3, axial_strain=0.4, steps=400)
    assert np.max(np.abs(a.q/a.p - b.q/b.p)[1:]) < 1e-3
    assert np.max(np.abs(a.volumetric_strain - b.volumetric_strain)) < 1e-5
    assert not np.array_equal(a.q, b.q)
    x, y = _opened_then_reversed(0, 20), _opened_then_reversed(2, 20)
    assert np.max(np.abs(x.stress - y.stress)) > 1e-3*np.max(np.abs(x.stress))


@pytest.mark.parametrize("rule", [1, 2, 5])
def test_increment_size_with_renew_rule(rule):
    """Along a 4 % path (and a reversal for rule 2) increments of 1e-3 and 1e-4 give
    stresses within 2 % (the birth angle, the loss fractions and the loaded births' stress
    come from the state at the start of the increment: first order in the increment, like
    the merge)."""
    mat = renewal(alpha_birth=0.0 if rule & 1 else 51.0, renew_rule=rule)
    path = [np.array([-1e-3, 1.1e-3, 0, 1e-4])]*40 + [np.array([5e-4, -5e-4, 0, 0])]*8
    a = hmicro.MaterialPoint(mat, p0=200e3)
    b = hmicro.MaterialPoint(mat, p0=200e3)
    worst = 0.0
    for d in path:
        a.update(d)
        for _ in range(10):
            b.update(d/10)
        worst = max(worst, np.max(np.abs(a.stress - b.stress))/np.max(np.abs(b.stress)))
    assert worst <= 2e-2, f"worst relative difference {worst:.2e}"


def _end_state(alpha0, rule_kw, p0=100e3, strain=0.6):
    m = renewal(alpha0=alpha0, **rule_kw)
    r = lab.drained_biaxial(m, p0=p0, axial_strain=strain, steps=int(round(1000*strain)))
    ea, ev = np.abs(r.data["axial_strain"]), r.data["volumetric_strain"]
    e = (1.0 + r.data["void_ratio"][0])*np.exp(-ev) - 1.0
    i = int(np.argmin(np.abs(ea - (strain - 0.1))))
    eta = r.data["q"]/r.data["p"]
    return e[-1], (ev[-1] - ev[i])/(ea[-1] - ea[i]), float(np.mean(eta[i:]))


def test_packing_rule_forgets_the_initial_density():
    """Drained compression at 100 kPa to 60 % from alpha_0 = 42.8 and 50 deg (e0 = 0.50 and
    0.60): with births at a fixed 51 deg the end void ratios stay 0.03 or more apart; with
    births at the packing's void ratio they end within 0.003, at constant volume
    (|deps_v/deps_1| < 0.01 over 50-60 %) and the same q/p within 0.03."""
    fixed = [_end_state(a0, dict(alpha_birth=51.0)) for a0 in (42.8, 50.0)]
    assert fixed[1][0] - fixed[0][0] > 0.03
    pack = [_end_state(a0, dict(alpha_birth=0.0, renew_rule=1)) for a0 in (42.8, 50.0)]
    assert abs(pack[1][0] - pack[0][0]) < 3e-3
    assert all(abs(dv) < 1e-2 for _, dv, _ in pack)
    assert abs(pack[1][2] - pack[0][2]) < 0.03


# --- RENEW_RULE 5 (and 7): the births carry the mean stress of the start of the increment
# (docs/critical_state.md#loaded-births)

def _hexagons(mat, statev, cohort):
    """Angle (rad), T1, l1, l2, weight and, from Eqs 15-16 and 22-23, the principal stresses
    s1, s2 and the area of every hexagon of one cohort."""
    n = mat.ndir
    names = mat.statev_names
    blk = lambda b: statev[names.index(f"{b}_{cohort}_001"):][:n]
    c, s, t, l1, l2, w = (blk(b) for b in ("COSA", "SINA", "T1", "L1", "L2", "W"))
    d1 = 0.5*l2/s
    d2 = l1 - 2.0*d1*c
    n1 = mat.kn*np.maximum(0.0, 2*mat.rg - d1)
    n2 = mat.kn*np.maximum(0.0, 2*mat.rg - d2)
    v = 0.5*(2*mat.rg)*l2*(l1 + d2)
    return dict(alpha=np.arctan2(s, c), t1=t, l1=l1, l2=l2, w=w, s1=2.0*n2*l1/v,
                s2=2.0*(n1*s - t*c)*l2/v, area=0.5*l2*(l1 + d2))


def test_loaded_births_at_the_start_are_the_initial_hexagons():
    """From an isotropic 200 kPa the first births (RENEW_RULE 5) are the initial hexagons
    themselves: alpha_0, their T1 and their overlaps (hmodel_init builds them in equilibrium
    with p0 and the packing's void ratio is theirs); births that just touch (RENEW_RULE 1) have
    T1 = 0 and another angle."""
    d = np.array([-1e-4, 0.0, 0.0, 0.0])
    p = hmicro.MaterialPoint(renewal(alpha_birth=0.0, renew_rule=5), p0=200e3)
    p.update(np.zeros(4))                         # the initial state, no births
    h1 = _hexagons(p.material, p.statev, 1)
    p.update(d)
    b = _hexagons(p.material, p.statev, 2)
    born = b["w"] > 0
    assert 5 <= np.count_nonzero(born) < p.material.ndir
    np.testing.assert_allclose(b["alpha"][born], p.material.alpha0*np.pi/180, rtol=0, atol=1e-11)
    for key in ("t1", "l1", "l2"):
        np.testing.assert_allclose(b[key][born], h1[key][0], rtol=1e-9)
    assert np.all(h1["t1"] < -0.1)                # T1 of the isotropic state (about -0.25 N)
    q = hmicro.MaterialPoint(renewal(alpha_birth=0.0, renew_rule=1), p0=200e3)
    q.update(d)
    j = _hexagons(q.material, q.statev, 2)
    assert np.all(j["t1"][born] == 0.0)
    assert np.all(np.abs(j["alpha"][born] - b["alpha"][born]) > 1e-4)


def test_loaded_births_carry_the_mean_stress():
    """From an anisotropic initial stress (250 / 200 kPa, p = 225 kPa; alpha_0 = 50 deg, where
    it is admissible) the initial hexagons
    carry the deviator (s1 != s2) while the first births carry the mean stress of the start
    of the increment, s1 = s2 = p (Eqs 22-23 from their stored overlaps and T1), at the
    packing's void ratio (their area is 2 pi rg^2 (1 + e), e of the start); and the stress
    returned includes them: above that of births that just touch (RENEW_RULE 1)."""
    stress0 = np.array([-250e3, -200e3, -225e3, 0.0])
    d = np.array([-1e-4, 2e-5, 0.0, 0.0])
    out = {}
    for rule in (1, 5):
        mat = renewal(alpha0=50.0, alpha_birth=0.0, renew_rule=rule)
        p = hmicro.MaterialPoint(mat, stress=stress0)
        p.update(np.zeros(4))
        e0, s0 = p.statev[3], p.stress.copy()
        h1 = _hexagons(p.material, p.statev, 1)
        p.update(d)
        out[rule] = p.stress.copy()
    pm = -0.5*(s0[0] + s0[1])
    assert pm == pytest.approx(225e3, rel=1e-12)
    assert np.max(np.abs(h1["s1"] - h1["s2"])) > 0.1*pm
    b = _hexagons(p.material, p.statev, 2)
    born = b["w"] > 0
    assert np.count_nonzero(born) >= 5
    np.testing.assert_allclose(b["s1"][born], pm, rtol=1e-9)
    np.testing.assert_allclose(b["s2"][born], pm, rtol=1e-9)
    np.testing.assert_allclose(b["area"][born], 2*np.pi*p.material.rg**2*(1.0 + e0), rtol=1e-10)
    assert -(out[5][0] + out[5][1]) > -(out[1][0] + out[1][1])


def test_loaded_births_tangent_on_loading():
    """DDSDDE equals a central finite difference (h = 1e-8, 1e-6 relative) on a loading path
    past the peak with RENEW_RULE 5: the births' stress enters with the derivative of their
    weight, their state (a function of the start of the increment) with none."""
    mat = renewal(alpha_birth=0.0, renew_rule=5)
    point = loaded(mat, 40, (-1e-3, 1.1e-3, 0.0, 1e-4))
    deps = np.array([-1e-4, 6e-5, 0.0, 2e-5])
    assert np.count_nonzero(point.statev[mat.layout.block("W", cohort=2)]) > 0
    # the births are loaded here (the packing's void ratio gives an admissible angle): the
    # same state with RENEW_RULE 1 gives another stress
    props1 = mat.props.copy()
    props1[12] = 1.0
    s1 = _call(props1, point.stress, point.statev, deps)[0]
    s5 = _call(mat.props, point.stress, point.statev, deps)[0]
    assert np.max(np.abs(s5 - s1)) > 1e-4*np.max(np.abs(s1))
    assert_tangent(point, deps, rtol=1e-6)


def _mean_eta(rule, p0, alpha0=42.8, strain=1.0):
    m = renewal(alpha0=alpha0, alpha_birth=0.0, renew_rule=rule)
    r = lab.drained_biaxial(m, p0=p0, axial_strain=strain, steps=int(round(1000*strain)))
    ea = np.abs(r.data["axial_strain"])
    i = int(np.argmin(np.abs(ea - 0.5)))
    return float(np.mean((r.data["q"]/r.data["p"])[i:]))


def test_loaded_births_flatten_m_over_the_pressure():
    """Drained compression to 100 %, alpha_0 = 42.8 deg, M as the mean q/p over 50-100 %
    (docs/critical_state.md: 0.661 / 0.679 at 100 / 400 kPa with births that just touch,
    0.646 / 0.647 with loaded births): M(400 kPa)/M(100 kPa) - 1 is above 2 % for RENEW_RULE 1
    and within 1 % for RENEW_RULE 5."""
    r1 = _mean_eta(1, 400e3)/_mean_eta(1, 100e3) - 1.0
    r5 = _mean_eta(5, 400e3)/_mean_eta(5, 100e3) - 1.0
    assert r1 > 0.02 and abs(r5) < 0.01, (r1, r5)
