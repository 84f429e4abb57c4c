"""Figs 9-15 of the paper with and without hexagon renewal (hmicro.paper_beyond,
docs/critical_state.md#the-papers-figures-with-renewal): what renewal changes and what it
does not, on the quick runs (36 directions, 250 increments per 10 %, to 40 %)."""
import pytest

from hmicro import paper_beyond as pb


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
