"""Figs 9-15 of the paper with and without hexagon renewal (hmicro.paper.renewal_figures,
docs/critical_state.md#the-papers-figures-with-renewal): what renewal changes and what it
does not, on the quick runs (36 directions, 250 increments per 10 %, to 100 %), with the
default rule (births at the packing's void ratio, loaded under the mean stress, RENEW_RULE = 5)."""
import numpy as np
import pytest

from hmicro.paper import renewal_figures as pb


@pytest.fixture(scope="module")
def runs():
    return pb.compute_renewal(quick=True)


def test_peak_unchanged_residual_levels_off(runs):
    """The first births are the initial hexagons (the packing's density, loaded under p0):
    the peak q/p (Fig. 9) is the paper model's within 1 %. At large strain the paper model keeps softening (q/p
    down by more than 0.1 from 30 to 60 %) while with renewal both q/p and the volume level
    off: over 50-100 % q/p stays within 0.06 of its mean (it waves as renewed cohorts open and
    are replaced), that mean is far above the paper model's, and |deps_v/deps_1| < 0.01."""
    p, r = runs.numbers["paper model"], runs.numbers["with renewal"]
    assert runs.settings["renew_rule"] == 5 and runs.settings["strain"] == pytest.approx(1.0)
    assert r["qp_peak"] == pytest.approx(p["qp_peak"], rel=0.01)
    assert p["qp_0.3"] - p["qp_0.6"] > 0.1
    c = runs.runs["with renewal"]["compression"]
    i = pb._at(c, 0.5)
    eta = c.q[i:]/c.p[i:]
    assert np.max(np.abs(eta - eta.mean())) < 0.06
    assert eta.mean() > p["qp_0.6"] + 0.3
    assert abs(r["dv_end"]) < 0.01
    # renewal replaces open hexagons: at the end at least twice the paper model's fraction of
    # hexagons carries force (quick runs: 0.35 with RENEW_RULE 5, 0.41 with 1, against 0.11)
    assert 1.0 - r["open_end"] > 2.0*(1.0 - p["open_end"])
    # the steep proportional paths (Fig. 15) liquefy with and without renewal
    for R in (-1.7, -2.0, -2.5):
        assert r["fig15"][R]["final_p"] < 1.0 and p["fig15"][R]["final_p"] < 1.0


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


@pytest.mark.parametrize("lam, ab, rule", [(0.0, 0.0, 0), (10.0, 51.0, 0), (10.0, 0.0, 1),
                                           (10.0, 0.0, 5)])
def test_pressure_enters_only_through_p_over_kn(lam, ab, rule):
    """The H-model's one force scale is the contact stiffness: at twice the confining pressure
    with kn and kt doubled the drained path is the same in q/p and in volumetric strain (to
    round-off), with and without renewal, births at 51 deg or at the packing's void ratio
    (just touching, or loaded: their overlaps are p/kn too).
    Hence M(p) at fixed constants is M(p/kn)
    (docs/critical_state.md#why-m-depends-on-the-pressure-and-what-removes-it)."""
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
    assert BEYOND_RULES["packing, births loaded"]["renew_rule"] == 5
    for label in BEYOND_RULES:
        assert text.count(f"| {label} |") == 12, label
