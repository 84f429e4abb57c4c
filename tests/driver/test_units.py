"""Unit slips (issue 10, item 9): values that are almost certainly in the wrong unit warn
(hmicro.UnitWarning) before the kernel runs, naming the likely unit; consistent unit systems
(SI, or kN/m, m, kPa) and the paper's tests do not warn. And no material point starts from a
pressure the user did not give."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

import hmicro
from hmicro import HModel, MaterialPoint, MicroDirectional, UnitWarning, lab

TABLE2 = dict(kn=1e6, kt=5e5, phi_g=20.0, alpha0=42.8, rg=1e-3, ndir=36)


@pytest.fixture
def no_unit_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error", UnitWarning)
        yield


def test_radian_friction_angle_warns_before_the_kernel_blames_alpha0():
    """phi_g = 0.35 (20 deg in radians): the warning names radians and the degree value,
    and comes before the kernel's ALPHA0 message."""
    with pytest.warns(UnitWarning, match=r"phi_g = 0.35 looks like radians \(0.35 rad = "
                                         r"20.1 deg\)"):
        m = HModel(**{**TABLE2, "phi_g": 0.35})
        with pytest.raises(hmicro.InitialStateError, match="ALPHA0 must lie in"):
            MaterialPoint(m, p0=200e3)


def test_radian_friction_angle_with_a_matching_alpha0_still_warns():
    """Issue 10: phi_g = 0.35 with an admissible ALPHA0 runs and peaks at 1.6 kPa; it must
    not run silently."""
    with pytest.warns(UnitWarning, match="radians"):
        m = HModel(**{**TABLE2, "phi_g": 0.35, "alpha0": 53.6})
    r = lab.drained_biaxial(m, p0=200e3, axial_strain=0.02, steps=50)
    assert r.q.max() < 5e3                        # what the slip gives: a material of dust


@pytest.mark.parametrize("cls,kw,name", [
    (HModel, {**TABLE2, "alpha0": 0.75}, "alpha0"),
    (MicroDirectional, dict(kn=2.6e7, kt=1.1e7, phi_g=10.0, theta_e=0.56, dens=2.0, ndir=43),
     "theta_e"),
    (MicroDirectional, dict(kn=2.6e7, kt=1.1e7, phi_g=0.17, theta_e=32.0, dens=2.0, ndir=43),
     "phi_g"),
])
def test_other_radian_angles_warn(cls, kw, name):
    with pytest.warns(UnitWarning, match=f"{name} = .* looks like radians"):
        try:
            cls(**kw)
        except hmicro.KernelError:
            pass                                  # the kernel may refuse it too: after


def test_cone_off_is_not_a_radian(no_unit_warning):
    """theta_e = 0 switches the extinction cone off: not an angle in radians."""
    MicroDirectional.paper_table1(theta_e=0.0, ndir=43)


def test_kpa_typed_as_pa_warns():
    """p0 = 200 with SI stiffnesses: kn/(2 rg p0) = 2.5e6, 1000 times the paper's 2500."""
    m = HModel(**TABLE2)
    with pytest.warns(UnitWarning, match=r"p0 = 200 looks like kPa typed as Pa: 200 kPa is "
                                         r"p0 = 200000 Pa"):
        MaterialPoint(m, p0=200.0)
    with pytest.warns(UnitWarning, match="kPa typed as Pa"):
        lab.drained_biaxial(m, p0=200.0, axial_strain=0.001, steps=5)
    with pytest.warns(UnitWarning, match="kPa typed as Pa"):
        HModel(**TABLE2, p0=200.0)                # PROPS P0 of an FE deck
    with pytest.warns(UnitWarning, match="kPa typed as Pa"):
        MaterialPoint(MicroDirectional.paper_table1(ndir=43, p0=109e3), p0=109.0)


def test_stiffness_and_length_slips_warn():
    """kn in kN/m beside p0 in Pa, and rg in mm typed as m."""
    for kw, match in (({"kn": 1e3, "kt": 5e2}, "kn looks like kN/m"),
                      ({"rg": 1.0}, "rg = 1 looks like millimetres")):
        with pytest.warns(UnitWarning, match=match):
            try:
                MaterialPoint(HModel(**{**TABLE2, **kw}), p0=200e3)
            except hmicro.InitialStateError:
                pass                              # the kernel's refusal comes after


def test_stiffness_ratio_and_percent_strains_warn():
    """kt in kN/m beside kn in N/m; a strain limit typed in percent."""
    with pytest.warns(UnitWarning, match=r"kt/kn = 0.0005 .* different units"):
        HModel(**{**TABLE2, "kt": 500.0})
    with pytest.warns(UnitWarning, match=r"de_max = 5 looks like a percentage.* de_max = 0.05"):
        try:
            HModel(**TABLE2, de_max=5.0)
        except hmicro.ConfigurationError:
            pass                                  # the kernel may refuse it: after


def test_consistent_units_do_not_warn(no_unit_warning):
    """SI (N/m, m, Pa) and the paper's kN/m, m, kPa give the same dimensionless response and
    no warning; neither do the paper's pressures 100-400 kPa or the 3D preset."""
    si = lab.drained_biaxial(HModel(**TABLE2), p0=200e3, axial_strain=0.02, steps=40)
    kpa = lab.drained_biaxial(HModel(**{**TABLE2, "kn": 1e3, "kt": 5e2}), p0=200.0,
                              axial_strain=0.02, steps=40)
    np.testing.assert_allclose(kpa.q*1e3, si.q, rtol=1e-9, atol=1e-6)
    for p in (100e3, 400e3):
        MaterialPoint(HModel(**TABLE2), p0=p)
    MaterialPoint(MicroDirectional.paper_table1(ndir=43), p0=109e3)
    HModel.paper_table2()


def test_no_pressure_the_user_did_not_give():
    """Issue 10: MaterialPoint(mat, p0=0.0) started at 200 kPa, because a zero STRESS makes
    the kernel take the material's P0 (the UMAT rule for hosts without initial stresses).
    Now p0 must be a positive pressure; without p0 the material's p0 is used only if it is
    > 0; an explicit all-zero stress keeps the documented UMAT rule."""
    t2 = HModel.paper_table2(ndir=36)             # p0 = 200 kPa in the material
    for bad in (0.0, -5.0, float("nan")):
        with pytest.raises(ValueError, match=r"p0 = .* is not a confining pressure"):
            MaterialPoint(t2, p0=bad)
    with pytest.raises(ValueError, match="no initial pressure: give p0"):
        MaterialPoint(HModel(**TABLE2))           # material p0 = 0 and no p0
    pt = MaterialPoint(t2)                        # the material's own p0, as documented
    np.testing.assert_allclose(pt.stress[:3], -200e3, rtol=1e-12)
    pt = MaterialPoint(t2, stress=np.zeros(4))   # the UMAT rule: STRESS = 0 -> PROPS P0
    np.testing.assert_allclose(pt.stress[:3], -t2.p0, rtol=1e-12)
