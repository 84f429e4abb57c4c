"""Bad input gets a clear error: never a NaN stress, never a crash; state left unchanged."""
import numpy as np
import pytest

import hmicro
from hmicro import _kernel
from umat_ctypes import call_umat


def mat(**kw):
    return hmicro.HModel.paper_table2(**kw)


@pytest.mark.parametrize("kw, match", [
    (dict(kn=-1.0), r"PROPS\(2\) = KN"),
    (dict(kt=0.0), r"PROPS\(3\) = KT"),
    (dict(phi_g=95.0), r"PHI_G .* must be in \(0, 90\) deg"),
    (dict(alpha0=0.0), r"ALPHA0"),
    (dict(rg=float("nan")), r"RG"),
    (dict(ndir=2), r"NDIR .* whole number from 4 to 720"),
    (dict(ndir=90.5), r"NDIR"),
    (dict(p0=-1.0), r"P0"),
])
def test_impossible_parameters_are_refused_with_their_name(kw, match):
    """An impossible parameter names itself, its value and its range."""
    with pytest.raises(hmicro.ConfigurationError, match=match) as exc:
        mat(**kw)
    assert not exc.value.recoverable


def _state_and_props():
    m = mat()
    p = hmicro.MaterialPoint(m, p0=200e3)
    return m, p


def test_too_few_state_variables():
    """Too few STATEV: the message gives the number needed and the formula."""
    m, _ = _state_and_props()
    stress = np.full(4, -200e3)
    stress[3] = 0
    s, sv, dd, pnewdt, _ = call_umat(stress, np.zeros(m.nstatv - 1), np.zeros(4), m.props, 3, 1)
    ddsdde, nsub, status, info = _kernel.hm_update(stress.copy(), np.zeros(m.nstatv - 1),
                                                   np.zeros(4), m.props, 3, 1)
    with pytest.raises(hmicro.ConfigurationError, match=r"NSTATV = 456, the model needs 457 "
                                                        r"for NDIR = 90"):
        hmicro.kernel.api.check(status, info, m.props)
    assert np.array_equal(s, stress) and np.all(np.isfinite(dd))


@pytest.mark.parametrize("cmname", [b"HMICRO", b"HMICRO\0\x05\x7fgarbage from a C buffer"])
def test_message_names_material_only(cmname, capfd):
    """A C or C++ host (OOFEM) passes CMNAME NUL-terminated with garbage after it: the fatal
    message names the material and nothing of the garbage (CI once saw 'HMICRO\\x05')."""
    m, _ = _state_and_props()
    stress = np.array([-200e3, -200e3, -200e3, 0.0])
    call_umat(stress, np.zeros(m.nstatv - 1), np.zeros(4), m.props, 3, 1, cmname=cmname,
              noel=7, npt=3)
    err = capfd.readouterr().err
    assert "hmicro UMAT error (material HMICRO, element 7, point 3): too few state" in err


@pytest.mark.parametrize("ntens, ndi, nshr", [(3, 2, 1), (5, 3, 2), (6, 2, 4)])
def test_unsupported_ntens(ntens, ndi, nshr):
    """Plane stress and other layouts are refused with NTENS, NDI and NSHR named."""
    m, _ = _state_and_props()
    stress = np.full(ntens, -1.0)
    _, _, status, info = _kernel.hm_update(stress, np.zeros(m.nstatv), np.zeros(ntens), m.props,
                                           ndi, nshr)
    with pytest.raises(hmicro.ConfigurationError, match=f"NTENS = {ntens}, NDI = {ndi}"):
        hmicro.kernel.api.check(status, info, m.props)


def test_unknown_model_and_too_few_props():
    props = mat().props
    for bad, match in ((np.r_[7.0, props[1:]], "unknown model id PROPS\\(1\\) = 7"),
                       (props[:6], "NPROPS = 6, the H-microdirectional model")):
        _, _, status, info = _kernel.hm_update(np.full(4, -1.0), np.zeros(500), np.zeros(4),
                                               np.ascontiguousarray(bad), 3, 1)
        with pytest.raises(hmicro.ConfigurationError, match=match):
            hmicro.kernel.api.check(status, info, bad)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_nonfinite_strain_is_refused_and_state_kept(bad):
    """A NaN/Inf strain increment (a diverging host iteration) is refused as recoverable;
    stress and state stay as they were."""
    _, p = _state_and_props()
    before = (p.stress.copy(), p.statev.copy())
    with pytest.raises(hmicro.IncrementError, match="NaN or Inf") as exc:
        p.update([-1e-4, bad, 0, 0])
    assert exc.value.recoverable
    assert np.array_equal(p.stress, before[0]) and np.array_equal(p.statev, before[1])


def test_oversized_increment_requests_a_cutback():
    """An increment above DE_MAX is refused as recoverable; via the UMAT it sets PNEWDT in
    (0, 1) and leaves STRESS and STATEV unchanged."""
    m, p = _state_and_props()
    with pytest.raises(hmicro.IncrementError, match="exceeds DE_MAX"):
        p.update([-0.2, 0, 0, 0])
    s, sv, dd, pnewdt, _ = call_umat(p.stress, p.statev, [-0.2, 0, 0, 0], m.props, 3, 1,
                                     pnewdt=-1.0)
    assert 0 < pnewdt < 1
    assert np.array_equal(s, p.stress) and np.array_equal(sv, p.statev)
    assert np.all(np.isfinite(dd))


def test_pnewdt_untouched_on_success():
    """PNEWDT is written only to request a cutback (CalculiX passes -1, Abaqus a large value)."""
    m, p = _state_and_props()
    for pn in (-1.0, 1.0e36):
        _, _, _, pnewdt, _ = call_umat(p.stress, p.statev, [-1e-4, 0, 0, 0], m.props, 3, 1,
                                       pnewdt=pn)
        assert pnewdt == pn


def test_fatal_error_prints_a_message_and_stops_the_host(capfd):
    """A configuration error through the UMAT prints the kernel's message on standard error
    with the material, element and point, and asks for a drastic cutback."""
    m, _ = _state_and_props()
    s, sv, dd, pnewdt, _ = call_umat(np.full(4, -1.0), np.zeros(10), np.zeros(4), m.props, 3, 1,
                                     pnewdt=-1.0, noel=12, npt=3)
    err = capfd.readouterr().err
    assert "hmicro UMAT error (material ABAQUSHMICRO, element 12, point 3)" in err
    assert "too few state variables: NSTATV = 10" in err
    assert 0 < pnewdt <= 1e-5


def test_inadmissible_alpha0_says_what_range_works():
    with pytest.raises(hmicro.InitialStateError, match=r"ALPHA0 must lie in \[41.83, 65.3\]"):
        hmicro.MaterialPoint(mat(alpha0=35.0), p0=200e3)


def test_tensile_or_missing_initial_stress():
    """A tensile initial stress, or zero STRESS with P0 = 0, is refused."""
    with pytest.raises(hmicro.InitialStateError, match="not compressive"):
        hmicro.MaterialPoint(mat(), stress=[100e3, 100e3, 100e3, 0])
    with pytest.raises(hmicro.InitialStateError, match="P0 > 0"):
        hmicro.MaterialPoint(mat(p0=0.0), stress=np.zeros(4))


def test_out_of_plane_strain_is_refused():
    """The 2D model with NTENS = 6 refuses non-zero 33, 13, 23 increments (3D elements)."""
    p = hmicro.MaterialPoint(mat(), p0=200e3, ntens=6)
    with pytest.raises(hmicro.ConfigurationError, match="is 2D"):
        p.update([-1e-4, 0, -1e-5, 0, 0, 0])
    p.update([-1e-4, 0, 1e-20, 0, 0, 0])  # round-off of a 3D expansion is accepted


def test_state_from_another_configuration_is_refused():
    """STATEV built for another NDIR, or corrupt, is refused with the reason."""
    p = hmicro.MaterialPoint(mat(ndir=90), p0=200e3)
    sv = np.r_[p.statev, np.zeros(10)]
    _, _, status, info = _kernel.hm_update(p.stress.copy(), sv, np.zeros(4), mat(ndir=92).props, 3, 1)
    with pytest.raises(hmicro.StateError, match="built for NDIR = 90 but PROPS has NDIR = 92"):
        hmicro.kernel.api.check(status, info, mat().props)
    sv = p.statev.copy()
    sv[20] = np.nan
    _, _, status, info = _kernel.hm_update(p.stress.copy(), sv, np.zeros(4), p.material.props, 3, 1)
    with pytest.raises(hmicro.StateError, match="corrupt"):
        hmicro.kernel.api.check(status, info, mat().props)
