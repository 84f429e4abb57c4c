"""hmicro.sweep and the executors: the summary table says what a lab run says, failed
points keep the kernel's message, and serial, local-process and real Dask LocalCluster runs
(2 workers) are bit-identical, for sweeps and for fits (Jacobian columns, multi-start)."""
import math
import os

import numpy as np
import pytest

import hmicro
from hmicro import lab
from hmicro.lab.executors import SerialExecutor, get_executor

P0 = 200e3
KW = dict(p0=P0, axial_strain=0.05, steps=100)
GRID = {"phi_g": [15.0, 20.0, 25.0], "alpha0": [40.0, 45.0, 50.0]}


@pytest.fixture(scope="module")
def mat():
    return hmicro.HModel.paper_table2(ndir=18)


@pytest.fixture(scope="module")
def serial_table(mat):
    return hmicro.sweep(mat, "drained_biaxial", params=GRID, executor="serial", **KW)


def test_table_is_what_the_lab_run_says(mat, serial_table):
    """Each row equals the summary read directly from the lab run of that point: the peak
    of q and its strain, sin phi = q/(2p) in 2D, the largest contraction, the end void ratio,
    and sin psi = -(de1 + de2)/(de1 - de2) around the peak."""
    t = serial_table
    assert len(t) == 9 and t.params == ["phi_g", "alpha0"]
    i = 4                                   # phi_g = 20, alpha0 = 45
    assert (t["phi_g"][i], t["alpha0"][i]) == (20.0, 45.0)
    r = lab.drained_biaxial(hmicro.HModel.paper_table2(ndir=18, phi_g=20.0, alpha0=45.0), **KW)
    k = int(np.argmax(r.q))
    assert t["q_peak"][i] == r.q[k] and t["axial_strain_peak"][i] == r.axial_strain[k]
    assert t["phi_peak"][i] == pytest.approx(math.degrees(math.asin(r.q[k]/(2*r.p[k]))),
                                             rel=1e-12)
    assert t["phi_end"][i] == pytest.approx(math.degrees(math.asin(r.q[-1]/(2*r.p[-1]))),
                                            rel=1e-12)
    assert t["max_contraction"][i] == np.max(r.volumetric_strain)
    assert t["void_ratio_end"][i] == r.void_ratio[-1]
    d1 = r.axial_strain[k + 1] - r.axial_strain[k - 1]
    d2 = r.lateral_strain[k + 1] - r.lateral_strain[k - 1]
    assert t["psi_peak"][i] == pytest.approx(math.degrees(math.asin(-(d1 + d2)/(d1 - d2))),
                                             rel=1e-12)


def test_table_trends_are_physical(serial_table):
    """More contact friction -> higher peak; looser packing (larger alpha0) -> lower peak and
    less dilatancy (among the admissible points)."""
    t = serial_table
    q = t["q_peak"].reshape(3, 3)
    psi = t["psi_peak"].reshape(3, 3)
    ok = np.isfinite(q)
    for j in range(3):
        col = q[:, j][ok[:, j]]
        assert np.all(np.diff(col) > 0)
    for i in range(3):
        row = q[i][ok[i]]
        assert np.all(np.diff(row) < 0) and np.all(np.diff(psi[i][ok[i]]) < 0)


def test_inadmissible_points_keep_the_kernels_message(serial_table):
    """alpha0 = 40 deg is below the admissible range for phi_g = 15 and 20 deg: NaN metrics
    and the kernel's ALPHA0 message, the rest of the sweep unaffected."""
    t = serial_table
    for i in range(len(t)):
        bad = t["alpha0"][i] == 40.0 and t["phi_g"][i] < 25.0
        assert bool(t["error"][i]) == bad
        if bad:
            assert "ALPHA0 must lie in" in t["error"][i] and math.isnan(t["q_peak"][i])


def test_proportional_paths_report_the_limit_state(mat):
    """R = -1.5 reaches a limit state (the conjugate stress peaks), R = -1 does not within
    5 %; where it occurs is the record of hmicro.stability.limit_state."""
    t = hmicro.sweep(mat, "proportional_strain", points=[{"phi_g": 20.0}], executor="serial",
                     p0=P0, R=-1.5, axial_strain=0.05, steps=100)
    r = lab.proportional_strain(mat, p0=P0, R=-1.5, axial_strain=0.05, steps=100)
    k = hmicro.stability.limit_state(r, -1.5)
    assert t["limit_state"][0] == 1 and t["limit_axial_strain"][0] == r.axial_strain[k]
    t = hmicro.sweep(mat, "proportional_strain", points=[{"phi_g": 20.0}], executor="serial",
                     p0=P0, R=-1.0, axial_strain=0.05, steps=100)
    assert t["limit_state"][0] == 0 and math.isnan(t["limit_axial_strain"][0])


def test_batches_keep_the_order():
    """Any batch size: the results come back in the items' order."""
    ex = SerialExecutor()
    items = list(range(23))
    for b in (1, 4, 7, 23, 50):
        assert ex.map(abs, [-i for i in items], batch=b) == items


def test_progress_only_on_a_terminal_or_when_asked(mat, capsys):
    hmicro.sweep(mat, "drained_biaxial", points=[{"phi_g": 20.0}], executor="serial", **KW)
    assert capsys.readouterr().err == ""
    hmicro.sweep(mat, "drained_biaxial", points=[{"phi_g": 20.0}], executor="serial",
                 progress=True, **KW)
    assert "1/1" in capsys.readouterr().err


def test_bad_sweep_arguments(mat):
    with pytest.raises(ValueError, match="unknown test 'biaxial'"):
        hmicro.sweep(mat, "biaxial", params=GRID)
    with pytest.raises(ValueError, match="'phi' is not a parameter of HModel"):
        hmicro.sweep(mat, "drained_biaxial", params={"phi": [1.0]})
    with pytest.raises(ValueError, match="unknown argument 'axial_strian' .did you mean "
                                         "'axial_strain'"):
        hmicro.sweep(mat, "drained_biaxial", params=GRID, axial_strian=0.1)
    with pytest.raises(TypeError, match="executor must be"):
        get_executor(object())


# ---------------------------------------------------------------- parallel --
def _require_dask():
    try:
        import distributed  # noqa: F401
    except ImportError:
        if os.environ.get("CI") == "true" or os.environ.get("HMICRO_REQUIRE_DASK"):
            raise
        pytest.skip("dask.distributed not installed (pip install 'hmicro[dask]')")


@pytest.fixture(scope="module")
def dask_client():
    _require_dask()
    from distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    client = Client(cluster)
    yield client
    client.close()
    cluster.close()


def _same_table(a, b):
    assert a.names == b.names
    for k in a.names:
        if k == "error":
            assert a[k] == b[k]
        else:
            np.testing.assert_array_equal(a[k], b[k])    # NaN == NaN, bit for bit otherwise


def test_sweep_serial_processes_dask_bit_identical(mat, serial_table, dask_client):
    procs = hmicro.sweep(mat, "drained_biaxial", params=GRID, executor=2, batch=2, **KW)
    dask = hmicro.sweep(mat, "drained_biaxial", params=GRID, executor=dask_client, **KW)
    assert "Dask" in dask.executor and "2 worker" in dask.executor
    _same_table(serial_table, procs)
    _same_table(serial_table, dask)


def test_fit_serial_processes_dask_bit_identical(dask_client):
    """A fit with a multi-start (starts as tasks) and its final Jacobian columns (as tasks):
    the same parameters, standard errors and cost, bit for bit."""
    true = hmicro.HModel(kn=2e6, kt=7e5, phi_g=24.0, alpha0=47.0, ndir=18)
    tests = []
    for p0 in (100e3, 300e3):
        r = lab.drained_biaxial(true, p0=p0, axial_strain=0.04, steps=20)
        tests.append(hmicro.LabTest.from_result(r, ["axial_strain", "q", "volumetric_strain"],
                                                label=f"t{int(p0)}"))
    start = hmicro.HModel(kn=1e6, kt=5e5, phi_g=20.0, alpha0=45.0, ndir=18)
    free = {"kn": (1e5, 1e8), "phi_g": (10, 40), "alpha0": (42, 60)}
    fits = [hmicro.fit(start, tests, free, executor=ex, multistart=1, seed=3)
            for ex in ("serial", 2, dask_client)]
    for f in fits[1:]:
        assert f.params == fits[0].params and f.stderr == fits[0].stderr
        assert f.cost == fits[0].cost
        np.testing.assert_array_equal(f.jacobian, fits[0].jacobian)


def test_cli_sweep_on_a_dask_scheduler(tmp_path, dask_client, capsys):
    """`hmicro sweep SPEC --scheduler tcp://...` writes the same CSV as `--workers 1`."""
    from hmicro.cli import main
    spec = tmp_path / "s.toml"
    spec.write_text('[material]\npreset = "paper_table2"\nndir = 18\n[test]\n'
                    'name = "drained_biaxial"\np0 = 200e3\naxial_strain = 0.03\nsteps = 60\n'
                    '[sweep]\nphi_g = [18.0, 22.0]\nalpha0 = [43.0, 47.0]\n')
    assert main(["sweep", str(spec), "--out", str(tmp_path / "a"), "--workers", "1"]) == 0
    assert main(["sweep", str(spec), "--out", str(tmp_path / "b"), "--scheduler",
                 dask_client.scheduler.address]) == 0
    out = capsys.readouterr().out
    assert "| q peak (kPa) |" in out
    assert (tmp_path / "a" / "sweep.csv").read_text() == (tmp_path / "b" / "sweep.csv").read_text()
    import numpy as _np
    a = _np.genfromtxt(tmp_path / "a" / "sweep.csv", delimiter=",", names=True, comments="#")
    assert len(a) == 4


def test_dilatancy_angle_is_zero_at_constant_volume_and_undefined_without_distortion():
    """sin psi = -de_v/(2 de_a - de_v): 0 in an undrained (isochoric) triaxial test, NaN on
    an isotropic path (no distortion); the 3D table has no void ratio (NaN)."""
    m = hmicro.MicroDirectional.paper_table1(ndir=13)
    t = hmicro.sweep(m, "undrained_triaxial", points=[{}], executor="serial",
                     axial_strain=0.01, steps=20)
    assert abs(t["psi_peak"][0]) < 1e-9 and abs(t["psi_max"][0]) < 1e-9
    assert math.isnan(t["void_ratio_end"][0])
    t = hmicro.sweep(m, "isotropic", points=[{}], executor="serial", p1=300e3, steps=10)
    assert math.isnan(t["psi_peak"][0]) and math.isnan(t["psi_max"][0])


def test_a_users_own_pool_is_used_and_left_open(mat, serial_table):
    """A concurrent.futures executor given by the caller runs the sweep and stays open."""
    import concurrent.futures as cf
    import multiprocessing
    # a fork server: this process may hold the Dask client's threads
    with cf.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("forkserver")) as pool:
        t = hmicro.sweep(mat, "drained_biaxial", params=GRID, executor=pool, **KW)
        assert pool.submit(abs, -3).result() == 3
    _same_table(serial_table, t)
