"""The fast point path: what the driver's records and a MaterialPoint call return is what
the kernel computed for that increment, whatever the path the arrays took (records written
by the kernel's point driver in place, the state copied by the compiled entry)."""
import numpy as np
import pytest

import hmicro
from hmicro import Step, lab
from hmicro.driver import Driver

P0 = 200e3


@pytest.fixture(scope="module")
def mat():
    return hmicro.HModel.paper_table2(ndir=36)


@pytest.fixture(scope="module")
def every_state(mat):
    """A drained test through the peak (sliding, a non-symmetric tangent) with the STATEV of
    every record kept."""
    return Driver(mat, p0=P0).run([Step("ESE", (0.03, P0, 0.0), 60)], fabric_at="all")


def test_records_are_the_state_after_each_increment(mat, every_state):
    """The recorded void ratio and fractions of each increment are the STATEV entries of the
    state kept at that record, and the recorded stress is that of a material point in it."""
    res, lay = every_state, mat.layout
    for i in range(len(res)):
        sv = res.statev(i)
        assert res.void_ratio[i] == sv[lay.index("VOID_RATIO")]
        assert res.fraction_sliding[i] == sv[lay.index("FRAC_SLIDE")]
        assert res.fraction_open[i] == sv[lay.index("FRAC_OPEN")]
    assert res.fraction_sliding[-1] > 0.1, "the path should reach sliding hexagons"


def test_recorded_tangent_is_the_increments_own(mat, every_state):
    """Record i holds the DDSDDE of increment i as the kernel returns it (row = stress
    component, column = strain component): a material point in the state of record i - 1,
    given the recorded strain increment, returns the same matrix. The tangent is not
    symmetric once hexagons slide, so a transposed record would differ by far more."""
    res = every_state
    pt = res.point(0)
    checked = 0
    for i in range(1, len(res)):
        pt.set_state(res.stress[i - 1], res.statev(i - 1), res.strain[i - 1])
        stress, dd, _ = pt.trial(res.strain[i] - res.strain[i - 1])
        np.testing.assert_allclose(stress, res.stress[i], rtol=1e-9, atol=1e-6)
        scale = np.abs(dd).max()
        np.testing.assert_allclose(res.ddsdde[i], dd, rtol=0, atol=1e-7*scale)
        if np.abs(dd - dd.T).max() > 1e-3*scale:
            checked += 1
    assert checked > 10, "the path should have non-symmetric tangents to tell rows and columns"


def test_cut_back_increment_is_recorded_like_the_others(mat):
    """An increment done in halves (cutbacks) is recorded from the state it ends in, with the
    same quantities as an increment done at once."""
    res = Driver(mat, p0=P0).run([Step("EEE", (0.08, 0.0, 0.0), 1)], fabric_at="all")
    assert res.cutbacks[-1] >= 1
    sv = res.statev(-1)
    assert res.void_ratio[-1] == sv[mat.layout.index("VOID_RATIO")]
    assert np.array_equal(res.point(-1).stress, res.stress[-1])


def test_trial_returns_new_arrays_and_leaves_the_point(mat):
    """trial gives the caller its own arrays (two trials do not share memory, nor with the
    point) and leaves the point as it was."""
    pt = hmicro.MaterialPoint(mat, p0=P0)
    before = (pt.stress.copy(), pt.statev.copy(), pt.strain.copy())
    d = np.array([-1e-4, 2e-5, 0.0, 0.0])
    a = pt.trial(d)
    b = pt.trial(d)
    for x, y in zip(a, b):
        assert np.array_equal(x, y) and not np.shares_memory(x, y)
    for x, y in zip((a[0], a[2]), (pt.stress, pt.statev)):
        assert not np.shares_memory(x, y)
    a[0][:] = 0.0
    assert np.array_equal(pt.stress, before[0]) and np.array_equal(pt.statev, before[1])
    assert np.array_equal(pt.strain, before[2])


@pytest.mark.parametrize("d", [[-1e-4, 0, 0], np.zeros((1, 4)), np.zeros((4, 1)), np.zeros(5)])
def test_dstrain_of_another_shape_is_refused(mat, d):
    """A strain increment that is not NTENS components is a ValueError naming NTENS, for an
    update as for a trial, and the point is unchanged."""
    pt = hmicro.MaterialPoint(mat, p0=P0)
    before = (pt.stress.copy(), pt.statev.copy(), pt.strain.copy())
    for call in (pt.update, pt.trial):
        with pytest.raises(ValueError, match="dstrain must have 4 components"):
            call(d)
    assert all(np.array_equal(x, y) for x, y in zip(before, (pt.stress, pt.statev, pt.strain)))


def test_dstrain_as_list_or_integers_equals_float64(mat):
    """A list, an integer array or a float32 array of the right length is converted to
    float64 exactly as numpy does: the same result bit for bit."""
    pt = hmicro.MaterialPoint(mat, p0=P0)
    d = np.array([-1e-4, 2e-5, 0.0, 0.0])
    ref = pt.trial(d)
    got = pt.trial(list(d))
    assert all(np.array_equal(x, y) for x, y in zip(ref, got))
    z = pt.trial(np.zeros(4, dtype=int))
    assert all(np.array_equal(x, y) for x, y in zip(pt.trial(np.zeros(4)), z))
    d32 = d.astype(np.float32)
    assert all(np.array_equal(x, y)
               for x, y in zip(pt.trial(d32.astype(np.float64)), pt.trial(d32)))


def test_refusal_details_belong_to_their_error(mat):
    """A refused call raises with the kernel's details (info) of that call; a later refusal
    of the same point does not change the first error's details."""
    pt = hmicro.MaterialPoint(mat, p0=P0)
    with pytest.raises(hmicro.IncrementError) as first:
        pt.trial([-0.2, 0.0, 0.0, 0.0])            # above DE_MAX
    info = np.array(first.value.info, copy=True)
    with pytest.raises(hmicro.IncrementError):
        pt.trial([-1e-4, np.nan, 0.0, 0.0])
    assert np.array_equal(first.value.info, info)
    assert np.any(info != 0)


def test_records_do_not_depend_on_the_runs_of_the_point_driver(mat):
    """The standard test's records do not depend on how the increments are grouped into runs
    of the kernel's point driver (kept fabric splits the runs)."""
    whole = lab.drained_biaxial(mat, P0, 0.02, 80)
    split = lab.drained_biaxial(mat, P0, 0.02, 80, fabric_at=(0.005, 0.0051, 0.01, 0.015))
    for name in ("stress", "strain", "ddsdde", "void_ratio", "iterations", "step"):
        assert np.array_equal(whole[name], split[name]), name


def test_trial_into_given_arrays_equals_trial(mat):
    """trial(d, out=...) writes into the caller's arrays exactly what trial(d) returns, and
    leaves the point as it was; arrays of another layout, or the point's own, are refused."""
    pt = hmicro.MaterialPoint(mat, p0=P0)
    pt.update(np.array([-2e-3, 4e-4, 0.0, 0.0]))
    d = np.array([-1e-4, 2e-5, 0.0, 0.0])
    before = (pt.stress.copy(), pt.statev.copy())
    out = (np.full(4, np.nan), np.full((4, 4), np.nan, order="F"), np.full(mat.nstatv, np.nan))
    got = pt.trial(d, out=out)
    assert got is out
    assert all(np.array_equal(x, y) for x, y in zip(pt.trial(d), out))
    assert np.array_equal(pt.stress, before[0]) and np.array_equal(pt.statev, before[1])
    bad = [(np.empty(4), np.empty((4, 4)), np.empty(mat.nstatv)),                 # C order
           (np.empty(4), np.empty((4, 4), order="F"), np.empty(mat.nstatv - 1)),
           (np.empty(4), np.empty((4, 4), order="F"), pt.statev)]
    for o in bad:
        with pytest.raises(ValueError, match="out must"):
            pt.trial(d, out=o)
    assert np.array_equal(pt.statev, before[1])
