"""The material-point driver: mixed control, constraints, cutbacks, errors, results I/O."""
import numpy as np
import pytest

import hmicro
from hmicro import Step, DriverError, Result, lab
from hmicro.driver import Driver, run

P0 = 200e3


@pytest.fixture(scope="module")
def mat():
    return hmicro.HModel.paper_table2(ndir=36)


@pytest.fixture(scope="module")
def drained(mat):
    return lab.drained_biaxial(mat, P0, axial_strain=0.04, steps=200, fabric_at=(0.0, 0.02))


def test_mixed_control_holds_stress_every_increment(drained):
    """Drained biaxial: the stress-controlled lateral stress equals p0 within tol * scale
    (default tol = 1e-5, scale = p0) at every increment; the strain-controlled axial strain is
    exactly on its linear ramp and the shear strain stays zero."""
    assert np.max(np.abs(drained.sigma2 - P0)) <= 1e-5*P0*(1 + 1e-9)
    assert np.all(np.abs(drained.sigma2 - P0)[1:] <= drained.stress_tolerance[1:])
    assert drained.stress_tolerance[1:] == pytest.approx(1e-5*P0)


def test_tight_tolerance_changes_nothing_physical(mat, drained):
    """Tolerance 1e-10 instead of 1e-5: the lateral stress is held to 2e-5 Pa, and q changes
    by less than 1e-5 p0 anywhere on the path (the residuals do not accumulate)."""
    tight = lab.drained_biaxial(mat, P0, axial_strain=0.04, steps=200, tol=1e-10)
    assert np.max(np.abs(tight.sigma2 - P0)[1:]) <= 1e-10*P0*(1 + 1e-9)
    assert np.max(np.abs(tight.q - drained.q)) < 1e-5*P0
    ramp = 0.04*np.arange(len(drained))/200
    assert np.max(np.abs(drained.axial_strain - ramp)) <= 1e-15
    assert np.all(drained.shear_strain == 0.0)
    assert np.all(drained.strain[:, 2] == 0.0), "plane strain: eps_33 = 0"


def test_newton_with_consistent_tangent_converges_fast(drained):
    """Newton on the kernel's DDSDDE (consistent tangent) needs at most 3 kernel calls per
    increment of 2e-4 axial strain and no cutback on the drained test."""
    assert drained.iterations[1:].max() <= 3
    assert drained.cutbacks.sum() == 0


def test_isochoric_keeps_volume(mat):
    """Undrained (isochoric) path: eps_v = 0 to round-off (1e-15) at every increment."""
    r = lab.undrained_biaxial(mat, P0, axial_strain=0.02, steps=100)
    assert np.max(np.abs(r.volumetric_strain)) <= 1e-15
    assert r.axial_strain[-1] == pytest.approx(0.02, abs=1e-15)


def test_proportional_keeps_ratio(mat):
    """Proportional path R = -1.5: eps2 = R eps1 to round-off along the whole path."""
    r = lab.proportional_strain(mat, P0, R=-1.5, axial_strain=0.02, steps=100)
    assert np.max(np.abs(r.lateral_strain + 1.5*r.axial_strain)) <= 1e-15


def test_proportional_minus_one_is_undrained(mat):
    """R = -1 is the isochoric test: same stresses to 1e-9 relative."""
    a = lab.proportional_strain(mat, P0, R=-1.0, axial_strain=0.02, steps=100)
    b = lab.undrained_biaxial(mat, P0, axial_strain=0.02, steps=100)
    np.testing.assert_allclose(a.stress, b.stress, rtol=1e-9, atol=1e-9*P0)


def test_full_stress_control_three_components(mat):
    """Stress control of 11, 22 and 12 together (three Newton unknowns): the targets are met
    within tolerance at every increment, and the isotropic path shows no shear strain beyond
    round-off (the isotropic fabric has no 11-12 coupling)."""
    st = [Step("SSS", (300e3, 250e3, 0.0), 20, name="stress path")]
    r = run(mat, st, p0=P0, tol=1e-9)
    f = np.arange(21)/20
    tol = 1e-9*300e3*(1 + 1e-9)
    assert np.max(np.abs(r.sigma1 - (P0 + f*100e3))) <= tol
    assert np.max(np.abs(r.sigma2 - (P0 + f*50e3))) <= tol
    assert np.max(np.abs(r.sigma12)) <= tol
    assert np.max(np.abs(r.shear_strain)) <= 1e-12


def test_relative_targets_equal_absolute(mat):
    """Targets given as changes from the start of the step give the same path."""
    a = run(mat, [Step("ESE", (0.01, P0, 0), 50)], p0=P0)
    b = run(mat, [Step("ESE", (0.01, 0.0, 0), 50, relative=True)], p0=P0)
    np.testing.assert_allclose(a.stress, b.stress, rtol=0, atol=1e-5*P0)


def test_cutback_recovers_a_refused_increment(mat):
    """A strain increment larger than the kernel accepts (DE_MAX = 0.05 by default) is
    halved and retried: one increment of 8 % gives the same state as two of 4 % (to
    round-off) and records one cutback."""
    one = run(mat, [Step("EEE", (0.08, 0.0, 0.0), 1)], p0=P0)
    two = run(mat, [Step("EEE", (0.08, 0.0, 0.0), 2)], p0=P0)
    assert one.cutbacks[-1] == 1
    np.testing.assert_allclose(one.stress[-1], two.stress[-1], rtol=1e-12, atol=1e-6)


def test_persistent_failure_names_step_and_increment(mat):
    """Asking for an axial stress beyond the peak strength (q peaks near 450 kPa at 200 kPa)
    under stress control cannot succeed: DriverError names the step and the increment."""
    steps = [Step("ESE", (0.001, P0, 0), 5, name="preload"),
             Step("SSE", (1.5e6, P0, 0), 20, name="stress beyond the peak")]
    with pytest.raises(DriverError) as info:
        run(mat, steps, p0=P0, max_cutbacks=4)
    err = info.value
    assert err.step == 1 and err.step_name == "stress beyond the peak"
    # sigma1 = 200 kPa + k * 65 kPa: the peak (about 650 kPa) is crossed near k = 7
    assert 5 <= err.increment <= 9
    assert "step 1" in str(err) and f"increment {err.increment}" in str(err)
    assert not isinstance(err, hmicro.KernelError)


def test_kernel_error_is_reported_with_step(mat):
    """A non-recoverable kernel error (a state that belongs to another direction count) is
    not cut back: DriverError at once, naming step and increment, the StateError as cause."""
    d = Driver(mat, p0=P0)
    d.point.statev[mat.layout.index("NDIR")] = 35.0    # the state's NDIR no longer matches
    with pytest.raises(DriverError) as info:
        d.run([Step("ESE", (0.001, P0, 0), 5, name="load")])
    err = info.value
    assert err.step == 0 and err.increment == 1
    assert isinstance(err.cause, hmicro.KernelError) and not err.cause.recoverable
    assert "after" not in err.reason, "no cutbacks for a fatal error"


def test_step_validation():
    """Free components must match the constraints; only E, S, F letters."""
    with pytest.raises(ValueError, match="constraint"):
        Step("EFE", (0.01, 0, 0), 10)
    with pytest.raises(ValueError, match="letters"):
        Step("EXE", (0.01, 0, 0), 10)
    with pytest.raises(ValueError, match="do not determine"):
        Step("FEE", (0, 0.01, 0), 10, constraints=[((0.0, 1.0, 0.0), 0.0)])


def test_results_describe_themselves(drained):
    """Named arrays, units and the sign convention; p and q from sigma1, sigma2."""
    for k in ("axial_strain", "lateral_strain", "volumetric_strain", "sigma1", "sigma2", "p",
              "q", "void_ratio", "stress", "strain"):
        assert k in drained.names
    assert drained.units["q"] == "Pa" and drained.units["axial_strain"] == "-"
    assert "compression positive" in drained.convention
    np.testing.assert_array_equal(drained.p, 0.5*(drained.sigma1 + drained.sigma2))
    np.testing.assert_array_equal(drained.sigma1, -drained.stress[:, 0])
    f = drained.fabric(drained.index_of("axial_strain", 0.02))
    assert f["alpha"].shape == (36,) and set(np.unique(f["regime"])) <= {-1, 0, 1, 2}


def test_csv_and_npz_round_trip(drained, tmp_path):
    """CSV and NPZ give back the arrays (CSV: repr precision, exact); NPZ also the fabric."""
    drained.to_csv(tmp_path / "r.csv")
    drained.to_npz(tmp_path / "r.npz")
    c = Result.read_csv(tmp_path / "r.csv")
    z = Result.from_npz(tmp_path / "r.npz")
    for k in ("q", "p", "axial_strain", "void_ratio", "stress", "strain"):
        np.testing.assert_array_equal(c[k], drained[k])
        np.testing.assert_array_equal(z[k], drained[k])
    np.testing.assert_array_equal(z.ddsdde, drained.ddsdde)
    assert z.fabric_indices == drained.fabric_indices
    np.testing.assert_array_equal(z.fabric(-1)["alpha"], drained.fabric(-1)["alpha"])
    assert c.meta["test"]["name"] == "drained_biaxial"
    assert z.material == drained.material


def test_toml_spec_equals_python_api(tmp_path):
    """A TOML spec and the Python call give identical results."""
    from hmicro.io.spec import run_spec
    spec = tmp_path / "t.toml"
    spec.write_text('[material]\npreset = "paper_table2"\nndir = 36\n[initial]\np0 = 200e3\n'
                    '[test]\nname = "drained_biaxial"\naxial_strain = 0.01\nsteps = 50\n'
                    '[output]\nnpz = "o/t.npz"\n')
    res, sp = run_spec(spec)
    ref = lab.drained_biaxial(hmicro.HModel.paper_table2(ndir=36), 200e3, axial_strain=0.01,
                              steps=50)
    np.testing.assert_array_equal(res.stress, ref.stress)
    assert (tmp_path / "o" / "t.npz").is_file()
    spec2 = tmp_path / "s.toml"
    spec2.write_text('[material]\npreset = "paper_table2"\nndir = 36\n[initial]\np0 = 200e3\n'
                     '[[step]]\ncontrol = "ESE"\ntarget = [0.01, 200e3, 0.0]\nincrements = 50\n')
    res2, _ = run_spec(spec2)
    np.testing.assert_array_equal(res2.stress, ref.stress)


def test_example_spec_runs(tmp_path):
    """examples/*.toml load (they are part of the documentation)."""
    from pathlib import Path
    from hmicro.io.spec import load_spec
    ex = Path(__file__).resolve().parents[2] / "examples"
    for f in sorted(ex.glob("*.toml")):
        if f.stem.startswith(("fit_", "sweep_")):
            continue            # `hmicro fit` / `hmicro sweep` specs: tests/fit/test_calibration.py
        load_spec(f)


def test_progress_bar_silent_by_default(mat, capsys):
    """No output unless progress=True, then a bar on stderr."""
    run(mat, [Step("ESE", (0.001, P0, 0), 5)], p0=P0)
    assert capsys.readouterr().err == ""
    run(mat, [Step("ESE", (0.001, P0, 0), 5)], p0=P0, progress=True)
    assert "5/5" in capsys.readouterr().err


def test_driver_continues_from_its_state(mat):
    """Two runs on one Driver continue the same path as one run with both steps."""
    d = Driver(mat, p0=P0)
    d.run([Step("ESE", (0.005, P0, 0), 25)])
    b = d.run([Step("ESE", (0.01, P0, 0), 25)])
    ref = run(mat, [Step("ESE", (0.005, P0, 0), 25), Step("ESE", (0.01, P0, 0), 25)], p0=P0)
    np.testing.assert_allclose(b.stress[-1], ref.stress[-1], rtol=1e-12)


def test_cli_run_and_biaxial(tmp_path, capsys):
    """`hmicro run SPEC` writes the spec's outputs; `hmicro biaxial` (now on
    lab.drained_biaxial) still reports the peak and writes CSV + PNG."""
    from hmicro.cli import main
    spec = tmp_path / "t.toml"
    spec.write_text('[material]\npreset = "paper_table2"\nndir = 36\n[initial]\np0 = 200e3\n'
                    '[test]\nname = "undrained_biaxial"\naxial_strain = 0.01\nsteps = 20\n'
                    '[output]\ncsv = "t.csv"\n')
    assert main(["run", str(spec)]) == 0
    r = Result.read_csv(tmp_path / "t.csv")
    assert len(r) == 21 and np.max(np.abs(r.volumetric_strain)) <= 1e-15
    assert main(["biaxial", "--out", str(tmp_path / "b"), "--steps", "200", "--ndir", "36",
                 "--axial-strain", "0.04"]) == 0
    out = capsys.readouterr().out
    assert "peak q" in out and (tmp_path / "b" / "drained_biaxial.png").is_file()


def test_toml_spec_for_the_3d_model_equals_python_api(tmp_path):
    """A spec with model = "microdirectional" gives the drained triaxial test of the Python API
    exactly, and examples/drained_triaxial.toml names a valid 3D test."""
    from pathlib import Path
    from hmicro.io.spec import load_spec, run_spec
    spec = tmp_path / "t3.toml"
    spec.write_text('[material]\nmodel = "microdirectional"\npreset = "paper_table1"\n'
                    'ndir = 43\n[initial]\np0 = 109e3\n[test]\nname = "drained_triaxial"\n'
                    'axial_strain = 0.02\nsteps = 40\n')
    res, _ = run_spec(spec)
    ref = hmicro.lab.drained_triaxial(hmicro.MicroDirectional.paper_table1(ndir=43), 109e3,
                                      0.02, 40)
    np.testing.assert_array_equal(res.q, ref.q)
    assert res.ntens == 6
    sp = load_spec(Path(__file__).resolve().parents[2]/"examples"/"drained_triaxial.toml")
    assert isinstance(sp["material"], hmicro.MicroDirectional) and sp["test"][0] == \
        "drained_triaxial"
    with pytest.raises(ValueError, match="unknown preset 'paper_table2' for model"):
        bad = tmp_path / "bad.toml"
        bad.write_text('[material]\nmodel = "microdirectional"\npreset = "paper_table2"\n'
                       '[test]\nname = "isotropic"\n')
        load_spec(bad)
