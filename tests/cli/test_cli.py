"""The command line as a newcomer meets it: every user mistake of issue 10 is one line on
standard error, ``hmicro: error: ...`` naming the file, the table and the key (and the nearest
valid key for a typo), exit status 2 and no traceback; ``--debug`` shows the traceback.

The tests run the installed ``hmicro`` script in a subprocess, as a user would."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import hmicro

_SCRIPT = Path(sys.executable).with_name("hmicro")
HMICRO = [str(_SCRIPT)] if _SCRIPT.is_file() else [sys.executable, "-m", "hmicro"]

GOOD_TEST = ('[initial]\np0 = 200e3\n[test]\nname = "drained_biaxial"\naxial_strain = 0.01\n'
             'steps = 20\n')
TABLE2 = 'kn = 1e6\nkt = 5e5\nphi_g = 20\nalpha0 = 42.8\nndir = 36\n'


def hmicro_cli(*args, cwd=None, env=None):
    e = dict(os.environ, **(env or {}))
    return subprocess.run(HMICRO + [str(a) for a in args], capture_output=True, text=True,
                          cwd=cwd, env=e, timeout=300)


def one_line_error(r, *fragments):
    """Exit status 2, exactly one line on stderr starting with 'hmicro: error:', no
    traceback, and every fragment in that line."""
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    errors = [ln for ln in lines if ln.startswith("hmicro: error:")]
    assert len(errors) == 1, r.stderr
    assert all(ln.startswith(("hmicro: error:", "hmicro: warning:")) for ln in lines), r.stderr
    assert "Traceback" not in r.stderr + r.stdout
    for f in fragments:
        assert f in errors[0], (f, errors[0])
    return errors[0]


# (file name, spec text, fragments the one-line message must contain)
BAD_SPECS = [
    # the lead's pre-stop hook, verbatim
    ("bad.toml", '[material]\nmodel = "hmodel"\nkn = 1e6\nalpha_0 = 40\n',
     ["bad.toml: [material] alpha_0: unknown key", "did you mean alpha0?"]),
    ("alpha_0.toml", "[material]\nkn = 1e6\nkt = 5e5\nphi_g = 20\nalpha_0 = 42.8\n" + GOOD_TEST,
     ["alpha_0.toml: [material] alpha_0: unknown key", "did you mean alpha0?"]),
    ("strian.toml", '[material]\npreset = "paper_table2"\n[initial]\np0 = 200e3\n[test]\n'
     'name = "drained_biaxial"\naxial_strian = 0.01\n',
     ["strian.toml: [test] axial_strian: unknown key", "did you mean axial_strain?"]),
    ("kt.toml", "[material]\nkn = 1e6\nphi_g = 20\nalpha0 = 42.8\n" + GOOD_TEST,
     ["kt.toml: [material] kt: missing", "tangential contact stiffness"]),
    ("kn.toml", '[material]\nkn = "1e6"\nkt = 5e5\nphi_g = 20\nalpha0 = 42.8\n' + GOOD_TEST,
     ["kn.toml: [material] kn: '1e6' is a string, not a number", "kn = 1e6 without quotes"]),
    ("steps.toml", '[material]\npreset = "paper_table2"\n[initial]\np0 = 200e3\n[test]\n'
     'name = "drained_biaxial"\nsteps = 10.7\n',
     ["steps.toml: [test] steps: 10.7 is not a whole number", "whole number"]),
    ("steps_huge.toml", '[material]\npreset = "paper_table2"\n[initial]\np0 = 200e3\n[test]\n'
     'name = "drained_biaxial"\nsteps = 1e12\n',
     ["[test] steps:", "out of range", "1,000,000"]),
    ("cycles.toml", '[material]\npreset = "paper_table2"\n[initial]\np0 = 200e3\n[test]\n'
     'name = "cyclic"\ncycles = 100000000\n',
     ["[test] cycles:", "out of range"]),
    ("iso.toml", '[material]\npreset = "paper_table2"\n[initial]\np0 = 200e3\n[[step]]\n'
     'control = "EFE"\ntarget = [0.01, 0, 0]\nisochoric = "yes"\n',
     ["iso.toml: [[step]] 1 isochoric: 'yes' is a string, not a boolean", "true or false"]),
    ("syntax.toml", '[material\npreset = "paper_table2"\n',
     ["syntax.toml: TOML syntax error", "line 1"]),
    ("initial.toml", '[material]\npreset = "paper_table2"\n[initial]\np_0 = 200e3\n[test]\n'
     'name = "drained_biaxial"\n', ["[initial] p_0: unknown key", "did you mean p0?"]),
    ("output.toml", '[material]\npreset = "paper_table2"\n' + GOOD_TEST + '[output]\n'
     'cvs = "a.csv"\n', ["[output] cvs: unknown key", "did you mean csv?"]),
    ("table.toml", '[material]\npreset = "paper_table2"\n[intial]\np0 = 200e3\n[test]\n'
     'name = "drained_biaxial"\n', ["intial: unknown top-level", "did you mean initial?"]),
    ("drvopt.toml", '[material]\npreset = "paper_table2"\n[driver]\nmax_iter = 0\n' + GOOD_TEST,
     ["[driver] max_iter: 0 is out of range", "from 1 to"]),
    ("tol.toml", '[material]\npreset = "paper_table2"\n[driver]\ntol = -1e-5\n' + GOOD_TEST,
     ["[driver] tol:", "> 0"]),
    ("testname.toml", '[material]\npreset = "paper_table2"\n[test]\nname = "drained_biaxal"\n',
     ["[test] name: unknown test 'drained_biaxal'", "did you mean 'drained_biaxial'?"]),
    ("nop0.toml", "[material]\n" + TABLE2 + '[test]\nname = "drained_biaxial"\nsteps = 20\n',
     ["[initial] p0: missing"]),
    # a kernel error: ALPHA0 outside the admissible range (the kernel's message and range)
    ("kernel.toml", '[material]\npreset = "paper_table2"\nalpha0 = 35\nndir = 36\n' + GOOD_TEST,
     ["kernel.toml: [material] alpha0:", "ALPHA0 must lie in [", "41.83", "65.3"]),
    ("ndir.toml", '[material]\npreset = "paper_table2"\nndir = 3\n' + GOOD_TEST,
     ["[material] ndir:", "from 4 to 720"]),
]


@pytest.mark.parametrize("name,text,fragments", BAD_SPECS, ids=[b[0] for b in BAD_SPECS])
def test_bad_spec_is_one_line(tmp_path, name, text, fragments):
    (tmp_path / name).write_text(text)
    one_line_error(hmicro_cli("run", name, cwd=tmp_path), *fragments)


def test_missing_spec_file(tmp_path):
    one_line_error(hmicro_cli("run", "nowhere.toml", cwd=tmp_path), "nowhere.toml",
                   "No such file")


def test_unwritable_output_folder(tmp_path):
    """The output folder is checked before the run (a regular file where a folder should be:
    unwritable even for root)."""
    (tmp_path / "blocker").write_text("")
    (tmp_path / "o.toml").write_text('[material]\npreset = "paper_table2"\n' + GOOD_TEST
                                     + '[output]\ncsv = "blocker/sub/out.csv"\n')
    one_line_error(hmicro_cli("run", "o.toml", cwd=tmp_path), "o.toml: [output] csv:",
                   "cannot create the folder", "writable folder")
    one_line_error(hmicro_cli("biaxial", "--out", tmp_path / "blocker" / "x", cwd=tmp_path),
                   "--out", "cannot create the folder")


def test_layout_ndir_3():
    one_line_error(hmicro_cli("layout", "--ndir", "3"), "--ndir 3", "NDIR",
                   "whole number from 4 to 720")


def test_biaxial_option_errors(tmp_path):
    one_line_error(hmicro_cli("biaxial", "--steps", "100000000", "--out", tmp_path),
                   "--steps 100000000", "1,000,000")
    one_line_error(hmicro_cli("biaxial", "--p0", "0", "--out", tmp_path), "--p0 0", "> 0")
    one_line_error(hmicro_cli("biaxial", "--steps", "1e8", "--out", tmp_path),
                   "invalid int value")
    one_line_error(hmicro_cli("biaxial", "--ndir", "1000", "--out", tmp_path), "--ndir",
                   "from 4 to 720")


def test_debug_shows_the_traceback(tmp_path):
    (tmp_path / "bad.toml").write_text('[material]\nmodel = "hmodel"\nkn = 1e6\nalpha_0 = 40\n')
    for argv in (("--debug", "run", "bad.toml"), ("run", "bad.toml", "--debug")):
        r = hmicro_cli(*argv, cwd=tmp_path)
        assert r.returncode != 0 and "Traceback" in r.stderr and "SpecError" in r.stderr


def test_version():
    r = hmicro_cli("--version")
    assert r.returncode == 0
    from importlib.metadata import version
    assert r.stdout.strip() == f"hmicro {version('hmicro')}" == f"hmicro {hmicro.__version__}"


def test_unit_slip_warning_comes_first_in_one_line(tmp_path):
    """phi_g in radians: a one-line warning naming radians comes before the kernel's
    ALPHA0 message; p0 in kPa typed as Pa: a warning, and the run goes on."""
    (tmp_path / "rad.toml").write_text('[material]\npreset = "paper_table2"\nphi_g = 0.35\n'
                                       'ndir = 36\n' + GOOD_TEST)
    r = hmicro_cli("run", "rad.toml", cwd=tmp_path)
    one_line_error(r, "ALPHA0")
    lines = r.stderr.splitlines()
    assert lines[0].startswith("hmicro: warning: phi_g = 0.35 looks like radians")
    assert lines[1].startswith("hmicro: error:")
    (tmp_path / "kpa.toml").write_text('[material]\npreset = "paper_table2"\nndir = 36\n'
                                       '[initial]\np0 = 200\n[test]\nname = "drained_biaxial"\n'
                                       'axial_strain = 0.001\nsteps = 5\n')
    r = hmicro_cli("run", "kpa.toml", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    warn = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(warn) == 1 and warn[0].startswith("hmicro: warning: p0 = 200")
    assert "kPa typed as Pa" in warn[0]


def test_layout_prints_the_deck_snippet_the_readme_shows():
    """README: `hmicro layout --markdown` gives the PROPS and STATEV tables and a deck
    snippet; plain `hmicro layout` too."""
    for argv in (("layout", "--markdown"), ("layout",)):
        r = hmicro_cli(*argv)
        assert r.returncode == 0, r.stderr
        assert "*USER MATERIAL, CONSTANTS=10" in r.stdout and "*DEPVAR\n457" in r.stdout
        if "--markdown" in argv:
            assert "| MODEL |" in r.stdout and "| NSUB |" in r.stdout
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    assert "hmicro layout --markdown" in readme


def test_biaxial_writes_the_result_csv_and_the_figure(tmp_path):
    """`hmicro biaxial` writes Result.to_csv's file (read back by Result.read_csv) and the
    figure of plot_result."""
    r = hmicro_cli("biaxial", "--out", tmp_path, "--steps", "100", "--ndir", "36",
                   "--axial-strain", "0.03")
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    res = hmicro.Result.read_csv(tmp_path / "drained_biaxial.csv")
    assert len(res) == 101 and res.axial_strain[-1] == pytest.approx(0.03)
    np.testing.assert_allclose(res.sigma2[1:], 200e3, rtol=1e-4)
    png = (tmp_path / "drained_biaxial.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert "peak q" in r.stdout


def test_matplotlib_is_a_core_dependency():
    """`pip install .` (no extras) gives a working `hmicro biaxial`: matplotlib is in the
    core dependencies of the installed package."""
    from importlib.metadata import requires
    core = [q for q in (requires("hmicro") or []) if "extra ==" not in q]
    assert any(q.replace(" ", "").startswith("matplotlib") for q in core), core


def test_biaxial_without_matplotlib_still_writes_the_csv(tmp_path):
    """Should matplotlib be missing all the same (a broken install), `hmicro biaxial` says
    so in one line and still writes the CSV and the peak (exit status 0)."""
    fake = tmp_path / "fake"
    (fake / "matplotlib").mkdir(parents=True)
    (fake / "matplotlib" / "__init__.py").write_text(
        'raise ImportError("No module named matplotlib (test stand-in)")\n')
    env = {"PYTHONPATH": str(fake) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    r = hmicro_cli("biaxial", "--out", tmp_path / "o", "--steps", "50", "--ndir", "36",
                   "--axial-strain", "0.02", env=env)
    assert r.returncode == 0, r.stderr
    assert r.stderr.strip() == ("hmicro: warning: matplotlib is not installed, no figure "
                                "written (pip install matplotlib)")
    assert (tmp_path / "o" / "drained_biaxial.csv").is_file()
    assert not (tmp_path / "o" / "drained_biaxial.png").exists()
    assert "peak q" in r.stdout


def test_readme_error_example_is_what_the_cli_prints(tmp_path):
    """The README's `hmicro run bad.toml` line is the CLI's output for the spec with a typo
    (the lead's pre-stop hook spec)."""
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    shown = [ln for ln in readme.splitlines() if ln.startswith("hmicro: error: bad.toml:")]
    assert len(shown) == 1
    (tmp_path / "bad.toml").write_text('[material]\nmodel = "hmodel"\nkn = 1e6\nalpha_0 = 40\n')
    r = hmicro_cli("run", "bad.toml", cwd=tmp_path)
    assert one_line_error(r) == shown[0]
