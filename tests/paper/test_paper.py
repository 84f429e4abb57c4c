"""The paper's section 3.2 reproduced (quick mode: 36 directions, 250 increments per 10 %):
the features the paper states, checked with physical tolerances; where ours differ from the
paper (residual plateau, extension plateau) the tests check our documented behaviour."""
import numpy as np
import pytest

from hmicro import paper


@pytest.fixture(scope="module")
def pr():
    return paper.compute(quick=True)


def test_fig8_void_ratio_matches_eq24(pr):
    """Fig. 8: the kernel's void ratio at a vanishing pressure follows Eq. 24,
    e = 4 sin a (1 + cos a)/pi - 1, within 1e-4, and e0 = 0.500 at 42.8 deg."""
    a = np.radians(pr.fig8["alpha0"])
    eq24 = 4*np.sin(a)*(1 + np.cos(a))/np.pi - 1
    np.testing.assert_allclose(pr.fig8["e_kernel"], eq24, atol=1e-4)
    assert pr.numbers["e0_table2"] == pytest.approx(0.500, abs=1e-3)
    assert np.all(np.diff(pr.fig8["e_kernel"]) > 0), "loose for large alpha0 (below 60 deg)"


def test_fig9_peak(pr):
    """Fig. 9: peak near 2 % (1-3 %) with phi_m near 31 deg (28-35 deg)."""
    n = pr.numbers
    assert 0.01 <= n["peak_axial_strain"] <= 0.03
    assert 28.0 <= n["phi_peak"] <= 35.0


def test_fig11_fabric(pr):
    """Fig. 11: at 2 % alpha has increased along the axial direction and decreased along
    the lateral one."""
    assert pr.numbers["dalpha_axial_deg"] > 0 > pr.numbers["dalpha_lateral_deg"]


def test_fig14_pressure_independence(pr):
    """Fig. 14: the q/p curves at 100-400 kPa converge: at 10 % they differ by less than
    0.05; peak q/p near 1 (0.9-1.2, i.e. 27-37 deg)."""
    lo, hi = pr.numbers["qp_10_range"]
    assert hi - lo < 0.05
    plo, phi = pr.numbers["qp_peak_range"]
    assert 0.9 <= plo <= phi <= 1.2


def test_no_residual_plateau_documented(pr):
    """Our documented difference (docs/paper.md note b): q/p keeps falling after the peak,
    to below 0.5 at 50 % axial strain, while the fraction of open hexagons grows."""
    n = pr.numbers
    assert n["qp_peak"] > n["qp_10"] > n["qp_20"] > n["qp_50"]
    assert n["qp_50"] < 0.5 and n["open_50"] > 0.5


def test_fig12_extension_plateau(pr):
    """Fig. 12: the extension branch levels off at a negative q no lower than -p0
    (paper: -p0; ours about -0.7 p0, note c)."""
    assert -200e3 <= pr.numbers["ext_min_q"] < -0.5*200e3


def test_fig15_critical_R(pr):
    """Fig. 15: a critical R exists between undrained (-1) and -1.6; the paper's -1.2
    within 0.25 for paths to 5 % axial strain."""
    assert -1.6 < pr.numbers["critical_R_5"] < -1.0
    assert pr.numbers["critical_R_5"] == pytest.approx(-1.2, abs=0.25)
    assert pr.numbers["critical_R_10"] >= pr.numbers["critical_R_5"], \
        "longer paths find limit states closer to the undrained path"


def test_fig15_liquefaction_and_d2w(pr):
    """Fig. 15: for R = -2.5 the stresses vanish (p < 1 kPa); for R = -1.5 the first
    negative second-order work is on the increment leaving the limit state."""
    f = pr.numbers["fig15"]
    assert f[-2.5]["final_p"] < 1e3
    assert f[-1.5]["peak"] is not None
    assert f[-1.5]["first_neg_d2w"] == f[-1.5]["peak"]


def test_reproduce_writes_figures_and_table(tmp_path, pr, monkeypatch):
    """hmicro paper: the PNG figures and the markdown table with paper and hmicro columns."""
    from hmicro.paper import figures
    files = figures.paper_figures(pr, tmp_path)
    for name in ("fig08_void_ratio", "fig09_10_drained_compression", "fig11_opening_angle",
                 "fig12_13_compression_extension", "fig14_stress_ratio", "fig15_proportional",
                 "fig15_second_order_work"):
        assert (tmp_path / f"{name}.png").stat().st_size > 10_000
    md = paper.table_markdown(pr)
    assert "| figure | quantity | paper | hmicro | note |" in md
    assert "31 deg" in md and "-1.2" in md and "Notes" in md
    assert len(files) >= 7
