"""Section 2 of the paper reproduced (microdirectional model, Table 1; quick mode: a fifth of
the increments): the features the paper states, with physical tolerances; the liquefaction
the paper reports for a large cone is a documented difference
(docs/microdir.md#undrained-liquefaction, docs/paper.md note j)."""
import pytest

from hmicro import paper
from hmicro.paper import figures

P0 = 109e3


@pytest.fixture(scope="module")
def s2():
    return paper.compute_section2(quick=True)


def test_table1_hardening_contraction_dilation(s2):
    """Figs 3-4: at 109 kPa q rises at every increment to 20 %, the tangent over 1 % windows
    falls from the first window to the last by more than half; the volume contracts (more
    than 0.5 %, maximum between 1 and 10 % axial strain) then dilates (eps_v at 20 % below the
    maximum by more than 2 %)."""
    a = s2.numbers["p109"]
    assert a["monotonic"]
    t = a["tangent"]
    assert t[0.0] > t[0.04] > t[0.09] > t[0.14] > 0 and t[0.14] < 0.5*t[0.0]
    assert a["max_contraction"] > 5e-3 and 0.01 < a["max_contraction_at"] < 0.10
    assert a["ev"][0.20] < a["max_contraction"] - 2e-2


def test_validation_plastic_limit_grows_with_pressure(s2):
    """Fig. 5: with the Table 1 constants, q at 10 and 20 % grows with the confining pressure
    (by more than 10 % from 109 to 200 and from 200 to 300 kPa), and every curve rises
    monotonically (no softening in a homogeneous point)."""
    qs = [s2.numbers[f"p{int(p/1e3)}"] for p in paper.TABLE1_PRESSURES]
    for e in (0.10, 0.20):
        q = [x["q"][e] for x in qs]
        assert q[1] > 1.1*q[0] and q[2] > 1.1*q[1]
    assert all(x["monotonic"] for x in qs)


def test_unload_reload_at_200kPa(s2):
    """Fig. 3: unloading starts within 1 % of q = 200 kPa, is more than twice as stiff as the
    loading before it, reaches q = 0 with a permanent axial strain (> 0.1 %), and reloading
    gets back to the unloading q within 0.5 % axial strain of the unloading point."""
    u = s2.numbers["ur"]
    assert u["q_ur"] == pytest.approx(200e3, rel=0.01)
    assert u["k_unload"] > 2*u["k_load"]
    assert u["e_q0"] > 1e-3
    assert u["rejoin"] is not None and abs(u["rejoin"]) < 5e-3


def test_undrained_trend_with_theta_e(s2):
    """Section 2.2: undrained runs are isochoric (|eps_v| < 1e-15); the large cone (30 deg) is
    loose-like (p falls below 0.85 p0), the small one (5 deg) dense-like (p stays above
    0.98 p0, q at 10 % more than twice the large cone's). No liquefaction: p at 10 % is above
    p0 for the large cone (the documented difference)."""
    big, small = (s2.numbers["undrained"][t] for t in paper.UNDRAINED_THETA)
    assert big["max_abs_ev"] < 1e-15 and small["max_abs_ev"] < 1e-15
    assert big["p_min"] < 0.85*P0 and small["p_min"] > 0.98*P0
    assert small["q_10"] > 2*big["q_10"]
    assert big["p_10"] > P0


def test_eq8_cone_off_beside_hmodel(s2):
    """Eq. 8 with the cone off (200 kPa): the axial direction sticks at every record and its
    scaled normal force grows as kn DENS e1 to 1e-9; q at 10 % is more than twice that with
    the cone, and the tangent at 5 % is above 70 % of the initial elastic modulus (nearly
    elastic, 'too stiff'); the H-model's drained compression at 200 kPa peaks before 5 % and
    softens."""
    e = s2.numbers["eq8"]
    assert e["axial_sticks"]
    assert abs(e["slope_ratio"] - 1) < 1e-9 and e["max_dev"] < 1e-9
    assert e["q_off"][0.10] > 2*e["q_on"][0.10]
    assert e["tangent_off_5"] > 0.7*e["E_elastic"]
    h = e["hmodel"]
    assert h["peak_at"] < 0.05 and h["q_5"] < h["peak_q"]


def test_section2_table_and_figures(s2, tmp_path):
    """hmicro paper, section 2: the markdown table has a paper and an hmicro column, the
    liquefaction row and its note; four PNG figures are written."""
    md = paper.section2_markdown(s2)
    assert "| figure | quantity | paper | hmicro | note |" in md
    assert "liquefaction" in md and "54.7 deg" in md and "Eq. 8" in md
    rows = [l for l in md.splitlines() if l.startswith("| ") and not l.startswith("| figure")]
    assert all(l.count("|") == 6 for l in rows), "a cell contains a '|'"
    files = figures.section2_figures(s2, tmp_path)
    assert len(files) == 4
    for f in files:
        assert f.stat().st_size > 10_000
