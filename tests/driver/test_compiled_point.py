"""The C entry of a material point (hmicro._point over hmicro_update): the same numbers bit for
bit as the f2py entry (hm_trial) on a path through sliding, the kernel's refusals with the state
left as it was, arguments of another type or size refused before the kernel is called, and
memory that outlives the object that owns it."""
import gc
import pickle

import numpy as np
import pytest

import hmicro
from hmicro.kernel import api as K

P0 = 200e3
#: a biaxial-like increment: 60 of them reach 3 % axial strain, well into sliding
D = np.array([-5e-4, 1.5e-4, 0.0, 0.0])
NINC = 60


@pytest.fixture(scope="module")
def mat():
    return hmicro.HModel.paper_table2(ndir=36)


@pytest.fixture(scope="module")
def f2py_path(mat):
    """The states along the path by the f2py entry K.trial (hm_trial) alone."""
    pt = hmicro.MaterialPoint(mat, p0=P0)
    s, v, e = pt.stress.copy(), pt.statev.copy(), pt.strain.copy()
    props, info = np.ascontiguousarray(mat.props), np.zeros(4)
    out = []
    for _ in range(NINC):
        s, v, dd, nsub, status = K.trial(s, v, D, props, info)
        assert status == 0
        e = e + D
        out.append((s, v, e, dd, nsub))
    return pt, out


def _same(a, b):
    return all(np.array_equal(x, y) for x, y in zip(a, b))


def test_path_reaches_sliding(mat, f2py_path):
    _, states = f2py_path
    assert states[-1][1][mat.layout.index("FRAC_SLIDE")] > 0.1


def test_material_point_equals_f2py_entry(f2py_path):
    """MaterialPoint.update (the C entry) gives the f2py entry's stress, STATEV, strain,
    DDSDDE and sub-increments bit for bit at every increment; a trial from the same state
    gives the same too."""
    start, states = f2py_path
    pt = start.copy()
    for s, v, e, dd, nsub in states:
        tr = pt.trial(D)
        stress, ddsdde = pt.update(D)
        assert _same((pt.stress, pt.statev, pt.strain, pt.ddsdde), (s, v, e, dd))
        assert _same((stress, ddsdde), (s, dd)) and pt.nsub == nsub
        assert _same(tr, (s, dd, v))


def test_compiled_point_equals_f2py_entry(f2py_path):
    """A compiled point gives the f2py entry's numbers bit for bit by update(dstrain) in place,
    by trial + commit, and by trial_into from a given state."""
    start, states = f2py_path
    a, b = start.compiled(), start.compiled()
    s0, v0 = start.stress.copy(), start.statev.copy()
    out = (np.empty(4), np.empty((4, 4), order="F"), np.empty(start.statev.size))
    for s, v, e, dd, nsub in states:
        assert a.update(D) == 0
        assert _same((a.stress, a.statev, a.strain, a.ddsdde), (s, v, e, dd)) and a.nsub == nsub
        assert b.trial(D) == 0
        assert _same((b.trial_stress, b.trial_statev, b.trial_ddsdde), (s, v, dd))
        b.commit()
        assert _same((b.stress, b.statev, b.strain, b.ddsdde), (s, v, e, dd))
        assert start._c.trial_into(s0, v0, list(D), *out) == 0
        assert _same(out, (s, dd, v))
        s0, v0 = out[0].copy(), out[2].copy()


def test_list_and_strided_increments_equal_an_array(mat):
    """A list, a tuple and a strided float64 view give the numbers of a contiguous array."""
    c = hmicro.MaterialPoint(mat, p0=P0).compiled()
    strided = np.zeros((4, 3))
    strided[:, 1] = D
    ref = None
    for d in (D, list(D), tuple(D), strided[:, 1]):
        assert c.trial(d) == 0
        got = (c.trial_stress.copy(), c.trial_statev.copy(), c.trial_ddsdde.copy())
        ref = ref or got
        assert _same(got, ref)


@pytest.mark.parametrize("d, error", [
    (np.zeros(3), ValueError), (np.zeros(5), ValueError), (np.zeros((1, 4)), ValueError),
    ([0.0, 0.0, 0.0], ValueError), (np.zeros(4, dtype=np.float32), TypeError),
    (np.zeros(4, dtype=">f8"), TypeError), (["0", 0.0, 0.0, 0.0], TypeError), ("0000", TypeError),
    (None, TypeError)], ids=["3", "5", "1x4", "list3", "float32", "big-endian", "str-item",
                             "str", "None"])
def test_bad_increment_is_refused_before_the_kernel(mat, d, error):
    """An increment of another size or type is an exception (no kernel call) for every entry,
    and the state and the last trial are as they were."""
    c = hmicro.MaterialPoint(mat, p0=P0).compiled()
    assert c.trial(D) == 0
    keep = [x.copy() for x in (c.stress, c.statev, c.strain, c.ddsdde, c.trial_stress,
                               c.trial_statev, c.trial_ddsdde)]
    for call in (c.trial, c.update, lambda x: c.trial_from(c.stress, c.statev, x)):
        with pytest.raises(error, match="dstrain"):
            call(d)
    assert _same(keep, (c.stress, c.statev, c.strain, c.ddsdde, c.trial_stress, c.trial_statev,
                        c.trial_ddsdde))
    c.commit()                                     # the trial before is still the last one


def test_commit_counts_the_sub_increments_of_its_trial(mat):
    """commit() makes the last trial() the state with that trial's sub-increments: a
    trial_from or trial_into in between (from another state, another increment) changes
    neither what is committed nor its nsub."""
    c = hmicro.MaterialPoint(mat, p0=P0).compiled()
    assert c.trial(D*1e-2) == 0 and c.trial_nsub == 1
    keep = c.trial_stress.copy()
    big = np.array([-1.5e-2, 0.0, 0.0, 0.0])         # two sub-increments at DE_SUB = 1e-2
    assert c.trial_from(None, None, big)[3] == 2
    n = c.nstatv
    assert c.trial_into(None, None, big, np.empty(4), np.empty((4, 4), order="F"),
                        np.empty(n)) == 0
    c.commit()
    assert c.nsub == 1 and _same((c.stress,), (keep,))


@pytest.mark.parametrize("d, status", [([-1e-4, np.nan, 0.0, 0.0], 10),
                                       ([-1e-4, np.inf, 0.0, 0.0], 10),
                                       ([-0.2, 0.0, 0.0, 0.0], 11)], ids=["nan", "inf", "too-large"])
def test_refused_increment_leaves_the_state(mat, d, status):
    """A NaN, infinite or too large increment is the kernel's refusal (its status, the error
    MaterialPoint raises): stress, STATEV, strain and DDSDDE are left bit for bit as they
    came in, by update in place as by trial, and a refused trial cannot be committed."""
    pt = hmicro.MaterialPoint(mat, p0=P0)
    pt.update(D)
    c = pt.compiled()
    keep = [x.copy() for x in (c.stress, c.statev, c.strain, c.ddsdde)]
    assert c.update(np.array(d)) == status
    assert _same(keep, (c.stress, c.statev, c.strain, c.ddsdde))
    assert c.trial(d) == status
    assert _same(keep, (c.stress, c.statev, c.strain, c.ddsdde))
    assert _same((c.trial_stress, c.trial_statev), keep[:2])       # the start state
    with pytest.raises(ValueError, match="no successful trial"):
        c.commit()
    with pytest.raises(hmicro.IncrementError) as err:
        K.check(status, c.info, c.props)
    before = (pt.stress.copy(), pt.statev.copy(), pt.strain.copy(), pt.ddsdde.copy())
    with pytest.raises(hmicro.IncrementError) as err2:
        pt.update(d)
    assert err2.value.status == err.value.status == status
    assert _same(before, (pt.stress, pt.statev, pt.strain, pt.ddsdde))


def test_views_outlive_the_point_and_cannot_be_resized(mat):
    """The arrays of a compiled point stay valid (and keep their values) after the point is
    deleted; they cannot be resized nor PROPS made writable, and a second call writes into
    the same arrays."""
    c = hmicro.MaterialPoint(mat, p0=P0).compiled()
    assert c.trial(D) == 0
    views = (c.stress, c.statev, c.strain, c.ddsdde, c.trial_stress, c.trial_statev,
             c.trial_ddsdde, c.props, c.info)
    assert all(v is w for v, w in zip(views, (c.stress, c.statev, c.strain, c.ddsdde,
                                              c.trial_stress, c.trial_statev, c.trial_ddsdde,
                                              c.props, c.info)))
    values = [v.copy() for v in views]
    del c
    gc.collect()
    junk = [np.full(v.size, 7.0) for v in views for _ in range(20)]   # reuse freed memory
    assert _same(views, values) and len(junk) > 0
    for v in views:
        with pytest.raises(ValueError):
            v.resize(2 * v.size)
    with pytest.raises(ValueError):
        views[7].setflags(write=True)
    with pytest.raises(ValueError):
        views[7][0] = 3.0


def test_set_state_is_checked_whole(mat):
    """set_state converts array_like input as numpy does and refuses a wrong size without
    changing the point."""
    pt = hmicro.MaterialPoint(mat, p0=P0)
    c = pt.compiled()
    keep = c.statev.copy()
    with pytest.raises(ValueError, match="statev"):
        c.set_state(pt.stress, pt.statev[:-1])
    with pytest.raises(ValueError, match="ddsdde"):
        c.set_state(pt.stress * 2, pt.statev, pt.strain, np.zeros((4, 3)))
    assert np.array_equal(c.statev, keep) and np.array_equal(c.stress, pt.stress)
    c.set_state(list(pt.stress), pt.statev)
    assert np.array_equal(c.stress, pt.stress)


def test_compiled_point_checks_props_once(mat):
    """compiled_point refuses inadmissible PROPS and too few state variables with the
    kernel's error classes; Point refuses an NTENS the UMAT layer does not have."""
    bad = np.array(mat.props, dtype=np.float64)
    bad[1] = -1.0
    with pytest.raises(hmicro.ConfigurationError):
        K.compiled_point(bad, 4)
    with pytest.raises(hmicro.ConfigurationError, match="nstatv"):
        K.compiled_point(mat.props, 4, mat.nstatv - 1)
    with pytest.raises(ValueError, match="ntens"):
        K.Point(mat.props, 3, mat.nstatv)
    for props in ([], np.zeros(100001)):
        with pytest.raises(ValueError, match="1 to 100000 entries"):
            K.Point(props, 4, mat.nstatv)


def test_out_arrays_sharing_memory_are_refused(mat):
    """trial_into refuses out arrays that overlap the start state or each other (the kernel
    would read what it writes); MaterialPoint.trial refuses out views of its own arrays."""
    pt = hmicro.MaterialPoint(mat, p0=P0)
    n = pt.statev.size
    buf = np.empty(n + 8)
    dd = np.empty((4, 4), order="F")
    with pytest.raises(ValueError, match="share memory"):
        pt._c.trial_into(pt.stress, pt.statev, D, buf[:4], dd, buf[2:n + 2])
    with pytest.raises(ValueError, match="out must"):
        pt.trial(D, out=(np.empty(4), dd, pt.statev[:]))
    # out arrays overlapping each other: refused by MaterialPoint.trial too (the f2py way it
    # takes after the C entry's refusal wrote stress over the STATEV header, silently)
    before = pt.statev.copy()
    for out in ((buf[:4], dd, buf[:n]), (np.empty(4), buf[:16].reshape(4, 4, order="F"),
                                        buf[:n])):
        with pytest.raises(ValueError, match="out must"):
            pt.trial(D, out=out)
    assert np.array_equal(pt.statev, before)
    # nor may an out array be the point's own info (which the kernel writes in the same call)
    c = pt._c
    with pytest.raises(ValueError, match="info or props"):
        c.trial_into(pt.stress, pt.statev, D, c.info, dd, np.empty(n))


def test_copies_and_pickles_have_their_own_entry(mat):
    """A copy or an unpickled point has its own compiled entry: its refusal details do not
    change the original's, and it computes the same numbers."""
    pt = hmicro.MaterialPoint(mat, p0=P0)
    pt.update(D)
    for other in (pt.copy(), pickle.loads(pickle.dumps(pt))):
        assert other._c is not pt._c and not np.shares_memory(other._info, pt._info)
        with pytest.raises(hmicro.IncrementError):
            other.trial([-0.2, 0.0, 0.0, 0.0])
        assert _same(other.trial(D), pt.trial(D))


def test_material_point_takes_the_c_entry(mat, monkeypatch):
    """MaterialPoint's updates and trials with a float64 array or a list of floats go
    through the C entry (the f2py entries are not called); an integer array goes the f2py
    way, with the same numbers."""
    from hmicro.driver import point as mod
    pt = hmicro.MaterialPoint(mat, p0=P0)
    ref = pt.trial(D)
    calls = []

    def spy(f):
        def g(*a):
            calls.append(f)
            return f(*a)
        return g

    monkeypatch.setattr(mod, "_trial", spy(K.trial))
    monkeypatch.setattr(mod, "_trial_into", spy(K.trial_into))
    out = (np.empty(4), np.empty((4, 4), order="F"), np.empty(pt.statev.size))
    assert _same(pt.trial(D), ref) and _same(pt.trial(list(D), out=out), ref)
    assert _same(pt.update(tuple(D), commit=False), ref[:2])
    assert _same(pt.copy().update(D), ref[:2]) and _same(pt.copy().update(list(D)), ref[:2])
    assert calls == []
    z = pt.trial(np.zeros(4, dtype=int))
    assert calls == [K.trial] and _same(z, pt.trial(np.zeros(4)))


def test_state_read_before_an_update_keeps_its_values(mat):
    """The arrays of the state read before an update keep their values (each update leaves
    new arrays, as rebinding attributes did); an array read or assigned is the state of the
    next call (an in-place edit counts), also when that call is refused."""
    pt = hmicro.MaterialPoint(mat, p0=P0)
    hist = []
    for _ in range(3):
        pt.update(D)
        hist.append((pt.stress, pt.statev, pt.strain, pt.ddsdde))
    assert pt.stress is pt.stress
    for a, b in zip(hist, hist[1:]):
        assert not any(np.array_equal(x, y) or np.shares_memory(x, y) for x, y in zip(a, b))
    assert np.array_equal(hist[-1][2], 3 * D) and hist[-1][3].flags.f_contiguous
    # an in-place edit of the stress read from the point is the start of the next call
    ref = pt.copy()
    ref.set_state(pt.stress * 1.01, pt.statev, pt.strain)
    pt.stress[:] = pt.stress * 1.01
    assert _same(pt.trial(D), ref.trial(D))
    assert _same(pt.update(D), ref.update(D))
    assert _same((pt.stress, pt.statev, pt.strain), (ref.stress, ref.statev, ref.strain))
    # an assigned STATEV is the state; a refused call keeps it
    sv = pt.statev.copy()
    sv[mat.layout.index("NDIR")] = 35.0
    pt.statev = sv
    with pytest.raises(hmicro.StateError):
        pt.update(D)
    assert pt.statev is sv and sv[mat.layout.index("NDIR")] == 35.0


@pytest.mark.parametrize("ntens", [4, 6])
def test_microdirectional_point_equals_f2py_entry(ntens):
    """The 3D microdirectional model (NTENS = 6, and 4 for plane strain): the C entry's
    updates and a compiled point's equal the f2py entry bit for bit on a loading path with
    shear."""
    mat = hmicro.MicroDirectional.paper_table1()
    pt = hmicro.MaterialPoint(mat, p0=P0, ntens=ntens)
    d = np.array([-4e-4, 1e-4, 1.2e-4, 5e-5, 3e-5, -2e-5][:ntens])
    if ntens == 4:
        d[3] = 5e-5
    c = pt.compiled()
    s, v, props, info = pt.stress.copy(), pt.statev.copy(), pt._props, np.zeros(4)
    for _ in range(15):
        s, v, dd, _nsub, status = K.trial(s, v, d, props, info)
        assert status == 0
        stress, ddsdde = pt.update(d)
        assert c.update(d) == 0
        assert _same((stress, pt.statev, ddsdde), (s, v, dd))
        assert _same((c.stress, c.statev, c.ddsdde), (s, v, dd))
