"""Figs 9-15 of the paper with and without hexagon renewal (hmicro.paper.renewal_figures,
docs/critical_state.md#the-papers-figures-with-renewal): what renewal changes and what it
does not, on the quick runs (36 directions, 250 increments per 10 %, to 40 %)."""
import pytest

from hmicro.paper import renewal_figures as pb


@pytest.fixture(scope="module")
def runs():
    return pb.compute_renewal(quick=True)


def test_peak_unchanged_residual_levels_off(runs):
    """Births carry no force at first: the peak q/p (Fig. 9) and the pre-peak (Fig. 15 limit
    states of the steep paths) are those of the paper model within 1 %; at large strain the
    paper model keeps softening (q/p down by more than 0.05 from 30 to 40 %) while with
    renewal q/p levels off (within 0.05) well above it."""
    p, r = runs.numbers["paper model"], runs.numbers["with renewal"]
    assert r["qp_peak"] == pytest.approx(p["qp_peak"], rel=0.01)
    assert p["qp_0.3"] - p["qp_0.4"] > 0.05
    assert abs(r["qp_0.3"] - r["qp_0.4"]) < 0.05
    assert r["qp_0.4"] > p["qp_0.4"] + 0.2
    # renewal replaces open hexagons: far fewer open at 40 %
    assert r["open_end"] < 0.7*p["open_end"]
    for R in (-1.5, -1.7):
        assert r["fig15"][R]["peak_axial"] == pytest.approx(p["fig15"][R]["peak_axial"],
                                                            abs=0.002)


def test_files_and_table(runs, tmp_path):
    """The four side-by-side figures and the table are written; the table sets the paper's
    statements beside both models."""
    files = pb.renewal_figures(tmp_path, runs)
    names = {f.name for f in files}
    assert {"beyond_fig09_10.png", "beyond_fig12.png", "beyond_fig14.png",
            "beyond_fig15.png", "beyond_figs_results.md"} <= names
    for f in files:
        assert f.stat().st_size > 1000
    text = (tmp_path/"beyond_figs_results.md").read_text()
    assert "| figure | quantity | paper | paper model | with renewal |" in text
    assert text.count("\n| Fig.") >= 12


@pytest.mark.parametrize("lam, ab, rule", [(0.0, 0.0, 0), (10.0, 51.0, 0), (10.0, 0.0, 1)])
def test_pressure_enters_only_through_p_over_kn(lam, ab, rule):
    """The H-model's one force scale is the contact stiffness: at twice the confining pressure
    with kn and kt doubled the drained path is the same in q/p and in volumetric strain (to
    round-off), with and without renewal, births at 51 deg or at the packing's void ratio.
    Hence M(p) at fixed constants is M(p/kn)
    (docs/critical_state.md#why-m-depends-on-the-pressure-and-what-removes-it)."""
    import numpy as np
    import hmicro
    from hmicro import lab
    runs = []
    for f in (1.0, 2.0):
        m = hmicro.HModel.paper_table2(ndir=36, kn=1e6*f, kt=5e5*f, lambda_h=lam,
                                       alpha_birth=ab, renew_rule=rule)
        runs.append(lab.drained_biaxial(m, p0=100e3*f, axial_strain=0.2, steps=200))
    a, b = runs
    np.testing.assert_allclose(b.q/b.p, a.q/a.p, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(b.volumetric_strain, a.volumetric_strain, rtol=1e-8, atol=1e-12)
    # and the pressure does matter at fixed kn: the peak q/p falls from 100 to 400 kPa
    m = hmicro.HModel.paper_table2(ndir=36, lambda_h=lam, alpha_birth=ab, renew_rule=rule)
    c = lab.drained_biaxial(m, p0=400e3, axial_strain=0.2, steps=200)
    assert np.max(a.q/a.p) - np.max(c.q/c.p) > 0.05


def test_beyond_study_writes_every_rule(tmp_path):
    """``hmicro paper --beyond``'s drained and undrained study (hmicro.paper.beyond): both
    figures and one table row per rule, density and pressure, the packing rule included."""
    from hmicro.paper import beyond
    from hmicro.paper.renewal import BEYOND_RULES
    text = beyond(tmp_path, axial_strain=0.2, steps=100)
    for name in ("beyond_drained.png", "beyond_undrained.png", "beyond_results.md"):
        assert (tmp_path/name).stat().st_size > 1000
    assert "births at the packing void ratio" in BEYOND_RULES
    for label in BEYOND_RULES:
        assert text.count(f"| {label} |") == 12, label
