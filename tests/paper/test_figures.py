"""The figures, checked as drawn (issue 10, item 10): every text inside the figure (no clipped
title), every curve on the scale, legends clear of the tick and axis labels, every Cartesian
panel with labelled axes; and plot_result in the result's stress unit."""
from __future__ import annotations

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")   # a core dependency; importorskip for clarity
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.projections.polar import PolarAxes  # noqa: E402

import hmicro  # noqa: E402
from hmicro import lab, paper  # noqa: E402
from hmicro.analysis.plot import plot_result  # noqa: E402
from hmicro.paper import figures as paper_figures  # noqa: E402


@pytest.fixture(scope="module")
def figures(tmp_path_factory):
    out = tmp_path_factory.mktemp("figures")
    figs = []
    files = paper_figures.paper_figures(paper.compute(quick=True), out, figs)
    files += paper_figures.section2_figures(paper.compute_section2(quick=True), out, figs)
    assert len(files) == len(figs)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    for f in figs:
        FigureCanvasAgg(f)                        # pyplot.close left a bare canvas
        f.canvas.draw()
    return list(zip([p.name for p in files], figs))


def _texts(ax):
    """The label texts of an axes that a legend must not cover: tick labels, axis labels,
    title."""
    out = []
    for axis in (ax.xaxis, ax.yaxis):
        lo, hi = sorted(axis.get_view_interval())
        eps = 1e-9*(hi - lo)
        for tick in axis.get_major_ticks():      # only the ticks drawn, inside the limits
            if lo - eps <= tick.get_loc() <= hi + eps:
                out += [lab for lab in (tick.label1, tick.label2)
                        if lab.get_visible() and lab.get_text()]
    out += [t for t in (ax.xaxis.label, ax.yaxis.label, ax.title) if t.get_text()]
    return out


def _legends(fig):
    legs = list(fig.legends)
    for ax in fig.axes:
        if ax.get_legend() is not None:
            legs.append(ax.get_legend())
    return legs


def test_every_text_is_inside_the_figure(figures):
    """No clipped title or label (fig15_proportional had a title wider than its panel)."""
    for name, fig in figures:
        r = fig.canvas.get_renderer()
        fb = fig.bbox
        texts = [fig._suptitle] if fig._suptitle is not None else []
        for ax in fig.axes:
            texts += _texts(ax)
        for leg in _legends(fig):
            texts += leg.get_texts()
        for t in texts:
            bb = t.get_window_extent(r)
            assert (bb.x0 >= fb.x0 - 1 and bb.x1 <= fb.x1 + 1 and bb.y0 >= fb.y0 - 1
                    and bb.y1 <= fb.y1 + 1), (name, t.get_text(), bb, fb)


def test_every_curve_is_on_the_scale(figures):
    """All data points of every curve lie inside the axes limits (fig15_proportional had
    its R = -1 and -1.2 curves cut at 1500 kPa)."""
    for name, fig in figures:
        for ax in fig.axes:
            if isinstance(ax, PolarAxes):
                lo, hi = ax.get_ylim()
                for ln in ax.get_lines():
                    y = np.asarray(ln.get_ydata(), dtype=float)
                    y = y[np.isfinite(y)]
                    assert np.all((y >= lo - 1e-9) & (y <= hi + 1e-9)), (name, ln.get_label())
                continue
            (x0, x1), (y0, y1) = sorted(ax.get_xlim()), sorted(ax.get_ylim())
            for ln in ax.get_lines():
                if not isinstance(ln, Line2D) or ln.get_transform() != ax.transData:
                    continue                      # axhline/axvline: axes coordinates
                x = np.asarray(ln.get_xdata(), dtype=float)
                y = np.asarray(ln.get_ydata(), dtype=float)
                ok = np.isfinite(x) & np.isfinite(y)
                tx, ty = 1e-9*(x1 - x0), 1e-9*(y1 - y0)
                assert np.all((x[ok] >= x0 - tx) & (x[ok] <= x1 + tx)), (name, ln.get_label())
                assert np.all((y[ok] >= y0 - ty) & (y[ok] <= y1 + ty)), (name, ln.get_label(),
                                                                         y[ok].max(), y1)


def test_legends_do_not_cover_labels(figures):
    """No legend over a tick label, an axis label or a title (fig11's legend covered its
    225 deg label)."""
    for name, fig in figures:
        r = fig.canvas.get_renderer()
        for leg in _legends(fig):
            lb = leg.get_window_extent(r)
            for ax in fig.axes:
                for t in _texts(ax):
                    tb = t.get_window_extent(r)
                    assert not lb.overlaps(tb), (name, t.get_text())


def test_every_panel_has_labelled_axes(figures):
    """Every Cartesian panel with curves names its quantities on both axes (the right panel
    of fig14 had q/p and the fraction of open hexagons on one unlabelled axis)."""
    for name, fig in figures:
        for ax in fig.axes:
            if isinstance(ax, PolarAxes) or not ax.get_lines():
                continue
            assert ax.get_ylabel().strip(), (name, ax.get_title())
            if ax.get_xaxis().get_visible() and ax.get_xticklabels():
                assert ax.get_xlabel().strip() or any(
                    o is not ax and o.bbox.bounds == ax.bbox.bounds and o.get_xlabel()
                    for o in fig.axes), (name, ax.get_title())


def test_plot_result_follows_the_stress_unit(tmp_path):
    """Pa results are drawn in kPa (values / 1000); a result whose stresses are in kPa
    (paper units, stress_unit="kPa") is drawn as it is, not divided again; 3D results get
    the triaxial p and q."""
    mat = hmicro.HModel.paper_table2(ndir=36)
    r = lab.drained_biaxial(mat, p0=200e3, axial_strain=0.01, steps=20)
    fig = plot_result(r, tmp_path / "pa.png")
    ax = fig.axes[0]
    assert ax.get_ylabel() == "q = s1 - s2 (kPa)"
    np.testing.assert_allclose(ax.get_lines()[0].get_ydata(), r.q/1e3)
    kmat = hmicro.HModel(kn=1e3, kt=5e2, phi_g=20.0, alpha0=42.8, rg=1e-3, ndir=36)
    rk = lab.drained_biaxial(kmat, p0=200.0, axial_strain=0.01, steps=20)
    fig = plot_result(rk, tmp_path / "kpa.png", stress_unit="kPa")
    np.testing.assert_allclose(fig.axes[0].get_lines()[0].get_ydata(), rk.q)
    assert fig.axes[0].get_ylabel().endswith("(kPa)") and fig.axes[2].get_xlabel().endswith(
        "(kPa)")
    m3 = hmicro.MicroDirectional.paper_table1(ndir=43)
    r3 = lab.drained_triaxial(m3, 109e3, 0.01, 20)
    fig = plot_result(r3, tmp_path / "tri.png")
    assert fig.axes[0].get_ylabel() == "q = s1 - s3 (kPa)"
    assert fig.axes[2].get_xlabel() == "p = (s1 + 2 s3)/3 (kPa)"
