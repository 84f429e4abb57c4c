"""hmicro.fit: recovery of known parameters from noisy synthetic data, an honest misfit on
a curve hmicro did not make, the directions the data cannot determine, bad inputs, and the
`hmicro fit` command. Small NDIR and few increments: every fit here takes about a second."""
import math
from pathlib import Path

import numpy as np
import pytest

import hmicro
from hmicro import FitError, LabTest

ROOT = Path(__file__).resolve().parents[2]
#: known H-model parameters, not Table 2's
TRUE = dict(kn=2.0e6, kt=7.0e5, phi_g=24.0, alpha0=47.0, rg=1e-3, ndir=18)
START = dict(kn=1.0e6, kt=5.0e5, phi_g=20.0, alpha0=45.0, rg=1e-3, ndir=18)
FREE = {"kn": (1e5, 1e8), "kt": (1e4, 1e8), "phi_g": (5, 45), "alpha0": (30, 70)}
PRESSURES = (100e3, 200e3, 400e3)


def noisy_tests(material, kind, noise=0.01, seed=7, strain=0.06, steps=60):
    """Synthetic tests at three pressures: q and the volumetric strain with Gaussian noise of
    standard deviation `noise` times the largest magnitude of each series."""
    rng = np.random.default_rng(seed)
    out = []
    for p0 in PRESSURES:
        r = getattr(hmicro.lab, kind)(material, p0=p0, axial_strain=strain, steps=steps)
        lt = LabTest.from_result(r, names=["axial_strain", "q", "volumetric_strain"],
                                 label=f"{kind}{int(p0/1e3)}")
        for q in ("q", "volumetric_strain"):
            e = noise*np.max(np.abs(lt[q]))*rng.standard_normal(len(lt))
            e[0] = 0.0
            lt.data[q] = lt[q] + e
        out.append(lt)
    return out


@pytest.fixture(scope="module")
def hmodel_fit():
    tests = noisy_tests(hmicro.HModel(**TRUE), "drained_biaxial")
    return hmicro.fit(hmicro.HModel(**START), tests, FREE, executor="serial")


def test_recovery_hmodel_within_standard_errors(hmodel_fit):
    """Three pressures, 1 % noise, the issue's start: every parameter found back within 3 of
    its reported standard errors (the 99.7 % band) and within the stated tolerance of 5 %;
    the normalised RMS misfit is the noise level (1 %, here 0.5-1.5 %)."""
    f = hmodel_fit
    assert f.success
    for name in FREE:
        true = TRUE[name]
        err = abs(f.params[name] - true)
        assert err <= 3*f.stderr[name], (name, f.params[name], f.stderr[name])
        assert err <= 0.05*abs(true), name
        assert 0 < f.stderr[name] < 0.1*abs(true)
    for mf in f.misfit:
        for q, (_rms, rel, _mx) in mf.items():
            assert 0.005 < rel < 0.015, (q, rel)
    assert not f.undetermined, f.diagnostics
    assert f.material == hmicro.HModel(**{**TRUE, **f.params})


def test_fit_statistics_are_those_of_the_residuals(hmodel_fit):
    """cost = 1/2 sum of the normalised residuals recomputed here from fit.results and the
    data (weights 1, scale max|data|, 1/sqrt(n)); the correlation matrix is symmetric with a
    unit diagonal; each Result is at the data's axial strains."""
    f = hmodel_fit
    cost = 0.0
    for t, res in zip(f.tests, f.results):
        np.testing.assert_allclose(res.axial_strain, t["axial_strain"], rtol=1e-12, atol=1e-15)
        for q in ("q", "volumetric_strain"):
            r = (res[q] - t[q])/(np.max(np.abs(t[q]))*math.sqrt(len(t)))
            cost += 0.5*float(r @ r)
    assert f.cost == pytest.approx(cost, rel=1e-9)
    np.testing.assert_allclose(np.diag(f.correlation), 1.0, rtol=1e-12)
    np.testing.assert_allclose(f.correlation, f.correlation.T, atol=1e-12)
    rep = f.report()
    for name in FREE:
        assert f"| {name} |" in rep
    assert "Nothing flagged" in rep


def test_recovery_microdirectional():
    """The microdirectional model: kn, phi_g and theta_e found back from drained triaxial
    tests at three pressures with 1 % noise, within 3 standard errors and 5 %."""
    true = hmicro.MicroDirectional.paper_table1(ndir=13, kn=3.0e7, phi_g=12.0, theta_e=28.0)
    start = hmicro.MicroDirectional.paper_table1(ndir=13)
    tests = noisy_tests(true, "drained_triaxial", strain=0.05, steps=40, seed=11)
    free = {"kn": (1e6, 1e9), "phi_g": (3.0, 30.0), "theta_e": (10.0, 45.0)}
    f = hmicro.fit(start, tests, free, executor="serial")
    assert f.success
    for name in free:
        t = getattr(true, name)
        assert abs(f.params[name] - t) <= 3*f.stderr[name], (name, f.params[name], f.stderr)
        assert abs(f.params[name] - t) <= 0.05*t


def test_scale_invariance_is_named_as_undetermined():
    """Microdirectional stresses depend on kn*dens and kt/kn only, so (kn, kt, dens) free is
    one direction too many: the fit still matches the data but names the three parameters
    (correlations near 1 / a flat direction) in the report."""
    true = hmicro.MicroDirectional.paper_table1(ndir=13)
    tests = noisy_tests(true, "drained_triaxial", noise=0.0, strain=0.04, steps=30)[:2]
    start = hmicro.MicroDirectional.paper_table1(ndir=13, kn=3.0e7, dens=1.5)
    f = hmicro.fit(start, tests, {"kn": (1e6, 1e9), "kt": (1e5, 1e9), "dens": (0.5, 8.0)},
                   executor="serial")
    assert set(f.undetermined) == {"kn", "kt", "dens"}, f.diagnostics
    rep = f.report()
    section = rep.split("## What the data do not determine")[1]
    for n in ("kn", "kt", "dens"):
        assert n in section
    # the combinations are determined: kn*dens and kt/kn of the data's material
    assert f.params["kn"]*f.params["dens"] == pytest.approx(true.kn*true.dens, rel=0.01)
    assert f.params["kt"]/f.params["kn"] == pytest.approx(true.kt/true.kn, rel=0.01)


def hyperbolic_rowe(p0, n=61, strain=0.06):
    """A drained biaxial curve hmicro did not make: hyperbolic q = eps/(1/E + eps/q_ult)
    (E = 300 p0, q_ult = 2.2 p0) and Rowe's stress-dilatancy for the volumetric strain,
    sigma1/sigma3 = K (1 - deps_v/deps_1), K = tan^2(45 + phi_cv/2), phi_cv = 30 deg."""
    e = np.linspace(0.0, strain, n)
    q = e/(1.0/(300*p0) + e/(2.2*p0))
    K = math.tan(math.radians(45 + 15))**2
    ratio = (p0 + q)/p0
    dv = 1.0 - ratio/K                       # deps_v/deps_1, contraction positive
    ev = np.concatenate([[0.0], np.cumsum(0.5*(dv[1:] + dv[:-1])*np.diff(e))])
    return LabTest("drained_biaxial", p0, {"axial_strain": e, "q": q, "volumetric_strain": ev},
                   label=f"hyperbolic{int(p0/1e3)}")


def test_misfit_is_reported_honestly():
    """On a hyperbolic-Rowe curve the fit converges, and its report gives the misfit as it
    is: the RMS per test and quantity recomputed here from fit.results, and larger than the
    1 % of a fit to hmicro's own noisy data (the H-model softens, the hyperbola does not)."""
    tests = [hyperbolic_rowe(p) for p in PRESSURES]
    f = hmicro.fit(hmicro.HModel(**START), tests, FREE, executor="serial")
    assert f.success
    worst = 0.0
    rep = f.report()
    for t, res, mf in zip(f.tests, f.results, f.misfit):
        for q in ("q", "volumetric_strain"):
            rms = float(np.sqrt(np.mean((res[q] - t[q])**2)))
            assert mf[q][0] == pytest.approx(rms, rel=1e-12)
            rel = rms/np.max(np.abs(t[q]))
            worst = max(worst, rel)
            assert f"| {t.label} | drained_biaxial | {t.p0/1e3:g} | {len(t)} | {q} |" in rep
            assert f"{100*rel:.3g} %" in rep
    assert worst > 0.03


def test_bounds_that_exclude_the_start():
    t = noisy_tests(hmicro.HModel(**TRUE), "drained_biaxial", steps=20)
    with pytest.raises(FitError, match=r"free\['kn'\] = \(2e\+06, 1e\+08\) excludes the start"
                                       r" kn = 1e\+06"):
        hmicro.fit(hmicro.HModel(**START), t, {"kn": (2e6, 1e8)}, executor="serial")
    with pytest.raises(FitError, match="lower < upper"):
        hmicro.fit(hmicro.HModel(**START), t, {"phi_g": (30, 10)}, executor="serial")
    with pytest.raises(FitError, match="rg is fixed"):
        hmicro.fit(hmicro.HModel(**START), t, {"rg": (1e-4, 1e-2)}, executor="serial")


def test_inadmissible_start_gives_the_kernels_alpha0_message():
    """alpha0 = 35 deg with phi_g = 20 deg cannot carry the isotropic start: the kernel's
    message (with the admissible ALPHA0 range) is the fit's error."""
    t = noisy_tests(hmicro.HModel(**TRUE), "drained_biaxial", steps=20)
    bad = hmicro.HModel(**{**START, "alpha0": 35.0})
    with pytest.raises(FitError, match=r"start cannot be simulated.*ALPHA0 must lie in "
                                       r"\[ *41\.8\d*, *65\.3\d*\] deg"):
        hmicro.fit(bad, t, FREE, executor="serial")


def test_no_data_and_wrong_data():
    with pytest.raises(FitError, match="no data"):
        hmicro.fit(hmicro.HModel(**START), [], FREE, executor="serial")
    tri = LabTest("drained_triaxial", 1e5, {"axial_strain": [0, 0.01], "q": [0, 1e4]})
    with pytest.raises(FitError, match="drained_triaxial, which HModel .2D. cannot run"):
        hmicro.fit(hmicro.HModel(**START), [tri], FREE, executor="serial")
    flat = LabTest("drained_biaxial", 1e5, {"axial_strain": [0, 0.01], "q": [0, 0]})
    with pytest.raises(FitError, match="no quantity to fit"):
        hmicro.fit(hmicro.HModel(**START), [flat], FREE, executor="serial")


def test_multistart_keeps_the_best_and_lists_every_start():
    """A Latin-hypercube multi-start (scipy.stats.qmc): every start in the report, the
    inadmissible ones with the kernel's message, the best cost never above the given
    start's."""
    tests = noisy_tests(hmicro.HModel(**TRUE), "drained_biaxial", steps=20)
    f = hmicro.fit(hmicro.HModel(**START), tests, {"phi_g": (10, 40), "alpha0": (40, 60)},
                   multistart=3, seed=1, executor="serial")
    assert len(f.starts) == 4 and "## Starts" in f.report()
    costs = [s["cost"] for s in f.starts]
    assert f.cost <= costs[0] + 1e-12 and f.cost == pytest.approx(min(costs), rel=1e-6)


def test_cli_fit_writes_material_report_figure_and_csv(tmp_path, capsys):
    """`hmicro fit examples/fit_drained.toml --out DIR`: the fitted material.toml, completed
    with [initial] and [test], runs with `hmicro run`; report.md, fit.png and one CSV per
    test (readable as a lab test); the example's known parameters come back within 3 standard
    errors."""
    from hmicro.cli import main
    out = tmp_path / "fit"
    assert main(["fit", str(ROOT / "examples" / "fit_drained.toml"), "--out", str(out),
                 "--workers", "1"]) == 0
    assert "## Parameters" in capsys.readouterr().out
    for f in ("material.toml", "report.md", "fit.png", "db100.csv", "db200.csv", "db400.csv"):
        assert (out / f).is_file(), f
    import tomllib
    mat = tomllib.loads((out / "material.toml").read_text())["material"]
    true = dict(kn=2.0e6, kt=7.0e5, phi_g=24.0, alpha0=47.0)
    rep = (out / "report.md").read_text()
    for name, v in true.items():
        row = next(line for line in rep.splitlines() if line.startswith(f"| {name} |"))
        se = float(row.split("|")[4])
        assert abs(mat[name] - v) <= 3*se, (name, mat[name], se)
    # docs/calibration.md shows this fit's parameter table: it is the report's (4 digits)
    doc = (ROOT / "docs" / "calibration.md").read_text().split("## Worked example")[1]
    for name in true:
        row = next(line for line in doc.splitlines() if line.startswith(f"| {name} |"))
        assert float(row.split("|")[3]) == pytest.approx(mat[name], rel=1e-4), name
    spec = tmp_path / "run.toml"
    spec.write_text((out / "material.toml").read_text() + '[initial]\np0 = 100e3\n[test]\n'
                    'name = "drained_biaxial"\naxial_strain = 0.06\nsteps = 60\n')
    from hmicro.io.spec import run_spec
    res, _ = run_spec(spec)
    sim = hmicro.read_lab_test(out / "db100.csv")
    np.testing.assert_allclose(res.q, sim["q"], rtol=1e-6, atol=1.0)


def test_cli_fit_user_mistakes_are_one_line(tmp_path, capsys):
    """A typo in a spec key, a missing data file: one line naming file, table and key; exit 2."""
    from hmicro.cli import main
    spec = tmp_path / "f.toml"
    base = (ROOT / "examples" / "fit_drained.toml").read_text().replace(
        'file = "fit_data/', f'file = "{ROOT / "examples" / "fit_data"}/')
    spec.write_text(base.replace("multistart = 0", "multistrat = 0"))
    assert main(["fit", str(spec), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert str(spec) in err and "[fit] multistrat: unknown key; did you mean multistart?" in err
    spec.write_text(base.replace("kn = 1.0e6 ", 'kn = "1e6" '))
    assert main(["fit", str(spec), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "[material] kn: '1e6' is a string, not a number" in err
    spec.write_text(base.replace("kn = [1e5, 1e8]", "kn = [2e6, 1e8]"))
    assert main(["fit", str(spec), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"hmicro: error: {spec}: [fit]: free['kn']") and "excludes" in err
    spec.write_text(base.replace("db400.csv", "db999.csv"))
    assert main(["fit", str(spec), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "db999.csv" in err and "cannot read" in err
    from hmicro.cli.fit import load_sweep_spec
    sw = load_sweep_spec(ROOT / "examples" / "sweep_biaxial.toml")
    assert sw["test"] == "drained_biaxial" and sw["params"]["phi_g"] == [15.0, 20.0, 25.0, 30.0]
    bad = tmp_path / "s.toml"
    bad.write_text((ROOT / "examples" / "sweep_biaxial.toml").read_text().replace(
        "axial_strain = 0.10", "axial_strian = 0.10"))
    assert main(["sweep", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "[test] axial_strian: unknown key" in err


@pytest.mark.parametrize("kind, model, kw", [
    ("drained_biaxial", "h", dict(axial_strain=0.03, extension=True)),
    ("undrained_biaxial", "h", dict(axial_strain=0.02)),
    ("proportional_strain", "h", dict(axial_strain=0.02, R=-0.8)),
    ("oedometer", "h", dict(axial_strain=0.005)),
    ("isotropic", "h", dict(p1=400e3)),
    ("drained_triaxial", "m", dict(axial_strain=0.03)),
    ("undrained_triaxial", "m", dict(axial_strain=0.01)),
])
def test_every_test_kind_is_simulated_at_the_data_points(kind, model, kw):
    """A lab result read as a LabTest is simulated again exactly (same lab function, one
    increment per data interval); with uneven data (points dropped) the simulation is
    interpolated at the data's own values of the loading variable, within 1 % of the
    stress scale."""
    from hmicro.calibration.fitting import simulate_test
    mat = (hmicro.HModel(**START) if model == "h"
           else hmicro.MicroDirectional.paper_table1(ndir=13))
    r = getattr(hmicro.lab, kind)(mat, p0=200e3, steps=40, **kw)
    lt = LabTest.from_result(r)
    s = simulate_test(mat, lt, tol=1e-5)
    ctl = lt.control
    for q in ("q", "p", "sigma1"):
        if kind == "isotropic" and q != "p":
            continue
        np.testing.assert_array_equal(s[q], r[q]) if ctl == "axial_strain" else \
            np.testing.assert_allclose(s[q], r[q], rtol=1e-6)
    keep = np.r_[0, 1, 2, 5, 9, 14, 20, 27, 33, 40]
    uneven = LabTest(lt.test, lt.p0, {k: v[keep] for k, v in lt.data.items()}, lt.conditions)
    s2 = simulate_test(mat, uneven)
    np.testing.assert_allclose(s2[ctl], uneven[ctl], rtol=1e-9, atol=1e-12)
    for q in ("q", "sigma1"):
        np.testing.assert_allclose(s2[q], uneven[q], atol=0.01*np.max(np.abs(r["sigma1"])))
    if kind.startswith("undrained"):
        from hmicro.calibration.fitting import _model_series, _make_spec
        spec = _make_spec(lt, {}, ["pore_pressure"], None, {}, mat)
        lat = "sigma3" if kind.endswith("triaxial") else "sigma2"
        np.testing.assert_array_equal(_model_series(r, "pore_pressure", spec), 200e3 - r[lat])


def test_weights_enter_the_cost_as_documented():
    """weights={"q": 2} for every test and {(label, quantity): w} for one: the cost is
    1/2 sum (w (model - data)/(s sqrt(n)))^2, recomputed here from fit.results."""
    tests = noisy_tests(hmicro.HModel(**TRUE), "drained_biaxial", steps=20)
    lab0 = tests[0].label
    w = {"q": 2.0, (lab0, "volumetric_strain"): 0.5}
    f = hmicro.fit(hmicro.HModel(**START), tests, {"phi_g": (10, 40)}, weights=w,
                   executor="serial")
    cost = 0.0
    for t, res in zip(f.tests, f.results):
        for q in ("q", "volumetric_strain"):
            wq = 2.0 if q == "q" else (0.5 if t.label == lab0 else 1.0)
            r = wq*(res[q] - t[q])/(np.max(np.abs(t[q]))*math.sqrt(len(t)))
            cost += 0.5*float(r @ r)
    assert f.cost == pytest.approx(cost, rel=1e-9)


def test_fit_progress_only_when_asked_or_on_a_terminal(capsys):
    tests = noisy_tests(hmicro.HModel(**TRUE), "drained_biaxial", steps=10)[:1]
    hmicro.fit(hmicro.HModel(**START), tests, {"phi_g": (10, 40)}, executor="serial")
    assert capsys.readouterr().err == ""
    hmicro.fit(hmicro.HModel(**START), tests, {"phi_g": (10, 40)}, executor="serial",
               progress=True)
    err = capsys.readouterr().err
    assert "forward runs, cost" in err and err.endswith("\n")
