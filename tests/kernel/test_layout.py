"""PROPS and STATEV layouts by name (hmicro.kernel.Layout): built from the kernel's names,
they cover exactly the entries the kernel asks for (hm_nstatv), agree with the kernel's
name tables, and give 0-based offsets that address the values they name."""
from __future__ import annotations

import numpy as np
import pytest

import hmicro
from hmicro import _kernel, kernel
from hmicro.kernel.layouts import header_index

def _str(b) -> str:
    return (b.decode() if isinstance(b, bytes) else str(b)).strip()


MATERIALS = {
    "hmodel": lambda: hmicro.HModel.paper_table2(ndir=12),
    "hmodel_renewal": lambda: hmicro.HModel.paper_table2(ndir=12, lambda_h=5.0),
    "microdir": lambda: hmicro.MicroDirectional.paper_table1(ndir=13),
}


@pytest.fixture(params=sorted(MATERIALS))
def mat(request):
    return MATERIALS[request.param]()


def test_layout_covers_the_kernels_nstatv_and_names(mat):
    lay = mat.layout
    assert lay.nstatv == mat.nstatv == kernel.api.nstatv_for(mat.props)
    # the kernel's own names, entry by entry (hm_state_info), and nothing after the last
    names = [_str(_kernel.hm_state_info(mat.model, i, mat.ndir, lay.ncoh)[0])
             for i in range(1, mat.nstatv + 2)]
    assert lay.statev_names == names[:-1] and names[-1] == ""
    assert [e.offset for e in lay.statev] == list(range(lay.nstatv))
    assert lay.prop_names[:len(mat.props)] == mat.prop_names[:len(mat.props)]


def test_props_offsets_address_the_values_they_name(mat):
    lay = mat.layout
    assert mat.props[lay.props_index("MODEL")] == mat.model
    assert mat.props[lay.props_index("NDIR")] == mat.ndir
    assert mat.props[lay.props_index("KN")] == mat.kn
    assert mat.props[lay.props_index("P0")] == mat.p0
    assert type(mat).from_props(mat.props) == mat


def test_statev_offsets_address_the_state_they_name(mat):
    """The header entries of an initialised state: INIT = 1, MODEL, NDIR; each block holds
    ndir entries (per cohort)."""
    lay = mat.layout
    pt = hmicro.MaterialPoint(mat, p0=200e3)
    assert pt.statev[lay.index("INIT")] == 1.0
    assert pt.statev[lay.index("MODEL")] == mat.model
    assert pt.statev[lay.index("NDIR")] == mat.ndir
    assert 0.0 <= pt.fraction_sliding <= 1.0 and 0.0 <= pt.fraction_open <= 1.0
    stems = dict.fromkeys(e.name.split("_")[0] for e in lay.statev[len(lay.header):])
    nblock = 0
    for stem in stems:
        for c in (range(1, lay.ncoh + 1) if lay.ncoh > 1 else [None]):
            s = lay.block(stem, cohort=c)
            assert s.stop - s.start == mat.ndir
            nblock += 1
    assert len(lay.header) + nblock*mat.ndir == lay.nstatv


def test_renewal_layout_has_cohorts():
    plain, renewal = MATERIALS["hmodel"](), MATERIALS["hmodel_renewal"]()
    assert plain.ncoh == 1 and renewal.ncoh > 1
    assert renewal.layout.block("W").stop - renewal.layout.block("W").start \
        == renewal.ncoh*renewal.ndir
    with pytest.raises(KeyError):
        plain.layout.block("W")


def test_unknown_names_are_refused_with_the_model():
    lay = MATERIALS["microdir"]().layout
    with pytest.raises(KeyError, match="model 2 has no STATEV entry 'VOID_RATIO'"):
        lay.index("VOID_RATIO")
    with pytest.raises(KeyError, match="no PROPS entry 'ALPHA0'"):
        lay.props_index("ALPHA0")
    with pytest.raises(AttributeError, match="void_ratio"):
        _ = hmicro.MaterialPoint(MATERIALS["microdir"](), p0=200e3).void_ratio


@pytest.mark.parametrize("model, ndir", [(1, 12), (1, 90), (2, 13), (2, 151)])
def test_header_offsets_do_not_depend_on_ndir(model, ndir):
    lay = kernel.layout(model, ndir)
    for e in lay.header:
        assert header_index(model, e.name) == e.offset
    with pytest.raises(KeyError):
        header_index(model, lay.statev[len(lay.header)].name)


def test_materials_satisfy_the_protocol(mat):
    assert isinstance(mat, hmicro.Material)
    assert mat.ntens == (4 if mat.model == 1 else 6)
    f = mat.fabric(hmicro.MaterialPoint(mat, p0=200e3).statev)
    assert all(np.shape(v)[0] == mat.ndir for v in f.values())
