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
    assert mat.prop_names[-2:] == ["LAMBDA_H", "ALPHA_BIRTH"]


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


def test_rotation_by_a_grid_angle_is_exact():
    """Rotating the frame by k pi/ndir permutes the hexagons and their cohorts: the stress is
    the rotated stress to round-off."""
    mat = renewal()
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
