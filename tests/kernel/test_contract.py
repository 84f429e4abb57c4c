"""The UMAT contract under hostile input (the examples of the reliability review, each a
regression test):

* a refused call, recoverable or fatal, first call or later, in both models, gives STRESS and
  STATEV back bit for bit as they came in;
* overlaps that double precision cannot represent (kn/(2 rg p) above 1e10) are refused with the
  usable range, never computed into a silently wrong stress;
* corrupt STATEV (negative lengths, a non-unit (cos, sin) pair, negative SINA or OMEGA, zeroed
  blocks, blocks of another NDIR under a valid header, finite garbage) is refused, never
  written back as NaN;
* a DE_MAX or DE_SUB that would stall the host or not be honoured is refused at set-up;
* messages never print Fortran overflow asterisks.
"""
import numpy as np
import pytest

import hmicro
from hmicro import _kernel
from umat_ctypes import call_umat

pytestmark = pytest.mark.filterwarnings("ignore::hmicro.UnitWarning")  # hostile values on purpose

T2 = hmicro.HModel.paper_table2
T1 = hmicro.MicroDirectional.paper_table1


def raw_props(material, **index_values):
    """PROPS of a material with entries replaced by name (no Python-side validation)."""
    props = np.array(material.props, dtype=float)
    for name, value in index_values.items():
        props[material.prop_names.index(name)] = value
    return props


def loaded(material, ntens, steps=20):
    """A point after some compression with lateral expansion and shear (contacts sliding)."""
    p = hmicro.MaterialPoint(material, ntens=ntens)
    d = np.zeros(ntens)
    d[0], d[1], d[3] = -5e-4, 2e-4, 1e-4
    for _ in range(steps):
        p.update(d)
    return p


def umat_refuses_unchanged(stress, statev, dstran, props, ndi, nshr):
    """One umat_ call that must be refused: STRESS and STATEV come back bit for bit, PNEWDT is
    lowered. Returns the new PNEWDT."""
    s, sv, dd, pnewdt, _ = call_umat(stress, statev, dstran, props, ndi, nshr)
    assert pnewdt < 1.0, "the call was not refused"
    assert np.array_equal(s.view(np.uint64), np.asarray(stress).view(np.uint64))
    assert np.array_equal(sv.view(np.uint64), np.asarray(statev).view(np.uint64))
    assert np.all(np.isfinite(dd))
    return pnewdt


# ------------------------------------------------------------------ refusal changes nothing --
@pytest.mark.parametrize("props_kw", [dict(KN=np.finfo(float).max), dict(KN=1e20),
                                      dict(RG=1e-300), dict(P0=5e-324)],
                         ids=["kn_max", "kn_1e20", "rg_1e-300", "p0_denormal"])
def test_first_call_refused_leaves_zero_state(props_kw):
    """The first call with unrepresentable overlaps is refused (fatal, not a cutback that the
    host would retry forever) and STATEV stays all zero, STRESS as given."""
    props = raw_props(T2(), **props_kw)
    nst = T2().nstatv
    stress = np.zeros(4)
    if "P0" not in props_kw:
        stress[:3] = -200e3
    pnewdt = umat_refuses_unchanged(stress, np.zeros(nst), np.zeros(4), props, 3, 1)
    assert pnewdt <= 1e-6


@pytest.mark.parametrize("which", ["hmodel", "microdir"])
def test_recoverable_refusals_change_nothing(which):
    """NaN strain, an increment above DE_MAX: cutback asked for, stress and state unchanged."""
    mat, ntens = (T2(), 4) if which == "hmodel" else (T1(ndir=43), 6)
    p = loaded(mat, ntens)
    ndi, nshr = (3, 1) if ntens == 4 else (3, 3)
    for d in (np.full(ntens, np.nan), np.r_[-0.2, np.zeros(ntens - 1)]):
        pn = umat_refuses_unchanged(p.stress, p.statev, d, mat.props, ndi, nshr)
        assert 0.0 < pn < 1.0


@pytest.mark.parametrize("which", ["hmodel", "microdir"])
def test_fatal_refusals_change_nothing(which):
    """A state of another model, another NDIR, a corrupt entry: refused, nothing written."""
    mat, ntens = (T2(), 4) if which == "hmodel" else (T1(ndir=43), 6)
    p = loaded(mat, ntens)
    ndi, nshr = (3, 1) if ntens == 4 else (3, 3)
    d = np.zeros(ntens)
    d[0] = -1e-4
    bad = p.statev.copy()
    bad[1] = 3.0                                    # MODEL
    umat_refuses_unchanged(p.stress, bad, d, mat.props, ndi, nshr)
    bad = p.statev.copy()
    bad[-1] = np.inf
    umat_refuses_unchanged(p.stress, bad, d, mat.props, ndi, nshr)


# ------------------------------------------------------------------- corrupt STATEV ---------
def _hmodel_corruptions(point):
    n = point.material.ndir
    names = point.material.statev_names
    st = point.statev

    def blk(name):
        return names.index(f"{name}_001")

    out = {}
    for label, (idx, value) in {
        "negative_L1": (blk("L1") + 5, -abs(st[blk("L1") + 5])),
        "negative_L2": (blk("L2"), -1e-3),
        "non_unit_pair": (blk("COSA") + 3, 0.5),
        "negative_SINA": (blk("SINA") + 7, -st[blk("SINA") + 7]),
        "huge_T1": (blk("T1") + 2, 1e308),
        "nan_T1": (blk("T1") + 2, np.nan),
        "void_ratio": (names.index("VOID_RATIO"), -2.0),
    }.items():
        c = st.copy()
        c[idx] = value
        out[label] = c
    z = st.copy()
    z[blk("COSA"):] = 0.0
    out["zeroed_blocks"] = z
    # blocks of a 45-direction state placed under this state's header
    other = hmicro.MaterialPoint(T2(ndir=n//2)).statev
    o = st.copy()
    o[7:7 + len(other) - 7] = other[7:]
    out["other_ndir_blocks"] = o
    return out


@pytest.mark.parametrize("label", ["negative_L1", "negative_L2", "non_unit_pair",
                                   "negative_SINA", "huge_T1", "nan_T1", "void_ratio",
                                   "zeroed_blocks", "other_ndir_blocks"])
def test_corrupt_hmodel_state_is_refused(label):
    """Each corruption is refused as StateError naming the entry; nothing is written back."""
    p = loaded(T2(), 4)
    bad = _hmodel_corruptions(p)[label]
    d = np.array([-1e-4, 0.0, 0.0, 0.0])
    umat_refuses_unchanged(p.stress, bad, d, p.material.props, 3, 1)
    ddsdde, nsub, status, info = _kernel.hm_update(p.stress.copy(), bad.copy(), d,
                                                   p.material.props, 3, 1)
    with pytest.raises(hmicro.StateError, match=r"STATEV is corrupt: STATEV\(\d+\) = \w+ = |"
                                                r"STATEV does not hold"):
        hmicro.kernel.api.check(status, info, p.material.props)


@pytest.mark.parametrize("label", ["negative_OMEGA", "nan_GN", "zeroed_axis", "eps_inf"])
def test_corrupt_microdir_state_is_refused(label):
    """The microdirectional model's invariants: finite forces and strains, OMEGA >= 0, a unit
    cone axis when HAS_CONE = 1."""
    mat = T1(ndir=43)
    p = loaded(mat, 6)
    names = mat.statev_names
    st = p.statev.copy()
    if label == "negative_OMEGA":
        st[names.index("OMEGA_003")] = -0.5
    elif label == "nan_GN":
        st[names.index("GN_010")] = np.nan
    elif label == "zeroed_axis":
        st[names.index("HAS_CONE")] = 1.0
        st[names.index("AXIS1"):names.index("AXIS3") + 1] = 0.0
    else:
        st[names.index("EPS22")] = np.inf
    d = np.zeros(6)
    d[2] = -1e-4
    umat_refuses_unchanged(p.stress, st, d, mat.props, 3, 3)


# ----------------------------------------------------- unrepresentable overlaps -------------
@pytest.mark.parametrize("kn", [1e16, 1e17, 1e20])
def test_too_stiff_contacts_are_refused_with_the_range(kn):
    """KN = 1e16 was 0.5 % off, 1e17 6 % off, 1e20 'success' with zero stress: now refused,
    naming kn/(2 rg p) and its bound."""
    with pytest.raises(hmicro.ConfigurationError,
                       match=r"kn/\(2 rg p\) = .* must be at most 1e10"):
        hmicro.MaterialPoint(T2(kn=kn), p0=200e3)


def test_stiffest_accepted_contacts_are_accurate():
    """Just inside the bound (kn/(2 rg p) = 5e9) the isotropic state is still exact to the
    expected round-off, eps kn/(2 rg p) = 1e-6 of p."""
    p = hmicro.MaterialPoint(T2(kn=2e12), p0=200e3)
    assert np.allclose(p.stress[:3], -200e3, rtol=2e-6, atol=0)


@pytest.mark.parametrize("kw", [dict(rg=1e-300), dict(p0=5e-324)])
def test_tiny_lengths_and_pressures_have_a_readable_message(kw):
    """RG = 1e-300 or P0 = 5e-324 printed '*******' in an ALPHA0 message; now the stiffness
    range message with every number readable."""
    with pytest.raises(hmicro.ConfigurationError) as exc:
        hmicro.MaterialPoint(T2(**kw))
    assert "**" not in str(exc.value) and "ALPHA0" not in str(exc.value)


# ------------------------------------------------------------------- silent stalls ----------
def test_tiny_de_max_is_refused():
    """DE_MAX = 1e-300 made every increment a cutback, silently: refused at set-up."""
    with pytest.raises(hmicro.ConfigurationError, match=r"DE_MAX = 1e-300 .* in \[1e-6, 1\]"):
        T2(de_max=1e-300)


@pytest.mark.parametrize("make, de_sub_name", [(T2, "DE_SUB"), (T1, "DE_SUB")])
def test_de_sub_that_cannot_be_honoured_is_refused(make, de_sub_name):
    """DE_SUB = 1e-7 with the default DE_MAX (0.05) would need 500,000 sub-increments per call
    (6.5 s at NDIR 720, and the count was silently capped): refused with the smallest DE_SUB
    that works, and accepted once DE_MAX is lowered to match."""
    with pytest.raises(hmicro.ConfigurationError, match=rf"{de_sub_name} = 1e-7 .* at least "
                                                        r"5e-6.*10000 sub-increments"):
        make(de_sub=1e-7)
    make(de_sub=1e-7, de_max=1e-3)


def test_sub_increment_count_is_honoured():
    """With DE_SUB accepted, the sub-increment count is exactly ceil(|deps|/DE_SUB)."""
    mat = T2(de_sub=1e-5, de_max=1e-2)
    p = hmicro.MaterialPoint(mat)
    p.update([-9.5e-3, 0.0, 0.0, 0.0])
    assert p.statev[mat.statev_names.index("NSUB")] == 950


# ------------------------------------------------------------------------ messages ---------
@pytest.mark.parametrize("status", [10, 11, 12, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29])
@pytest.mark.parametrize("info", [[0, 0, 0, 0], [1e300, -1e300, 5e-324, 0.36],
                                  [np.nan, np.inf, -np.inf, 1e-300], [1e15, 2.5e17, 3, 1]])
@pytest.mark.parametrize("props", [T2().props, T1().props], ids=["hmodel", "microdir"])
def test_messages_never_print_asterisks(status, info, props):
    """Whatever the numbers, no message has Fortran's overflow asterisks or non-printable
    bytes."""
    msg = hmicro.kernel.api.message(status, np.array(info, dtype=float), props)
    assert "**" not in msg
    assert msg.isprintable() and msg.strip()
