"""TOML specs are checked against one schema (issue 10, item 8): unknown keys in every table
(with the nearest valid key), types, required keys, ranges; the errors carry the file, the
table and the key."""
from __future__ import annotations

from pathlib import Path

import pytest

import hmicro
from hmicro import SpecError
from hmicro.io.spec import load_spec, run_spec

HEAD = '[material]\npreset = "paper_table2"\nndir = 36\n'
TEST = '[test]\nname = "drained_biaxial"\naxial_strain = 0.01\nsteps = 20\n'
STEP = '[[step]]\ncontrol = "ESE"\ntarget = [0.01, 200e3, 0]\nincrements = 20\n'


def spec(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.parametrize("text,table,key,near", [
    ("colour = 1\n" + HEAD + TEST, "", "colour", ""),
    (HEAD + "ndri = 36\n" + TEST, "material", "ndri", "ndir"),
    (HEAD + "[initial]\npo = 200e3\n" + TEST, "initial", "po", "p0"),
    (HEAD + "[driver]\nmax_iters = 5\n" + TEST, "driver", "max_iters", "max_iter"),
    (HEAD + TEST + "stepz = 5\n", "test", "stepz", "steps"),
    (HEAD + "[initial]\np0 = 200e3\n" + STEP + "isochoric_ = true\n", "[[step]] 1", "isochoric_",
     "isochoric"),
    (HEAD + TEST + '[output]\npgn = "a.png"\n', "output", "pgn", "png"),
])
def test_unknown_keys_in_every_table(tmp_path, text, table, key, near):
    with pytest.raises(SpecError) as ei:
        load_spec(spec(tmp_path, text))
    e = ei.value
    assert (e.table, e.key) == (table, key)
    assert e.problem.startswith("unknown")
    if near:
        assert f"did you mean {near}?" in e.allowed
    assert str(e).startswith(f"{tmp_path / 's.toml'}: ")


def test_required_and_types(tmp_path):
    with pytest.raises(SpecError, match=r"\[material\]: missing; a spec needs a \[material\]"):
        load_spec(spec(tmp_path, TEST))
    with pytest.raises(SpecError, match=r"\[\[step\]\] 1 control: missing"):
        load_spec(spec(tmp_path, HEAD + "[[step]]\ntarget = [0.01, 200e3, 0]\n"))
    with pytest.raises(SpecError, match=r"\[material\] ndir: 36.5 is not a whole number"):
        load_spec(spec(tmp_path, HEAD.replace("36", "36.5") + TEST))
    with pytest.raises(SpecError, match=r"\[initial\] p0: -1.0 is not > 0"):
        load_spec(spec(tmp_path, HEAD + "[initial]\np0 = -1.0\n" + TEST))
    with pytest.raises(SpecError, match=r"\[test\] extension: 'no' is a string"):
        load_spec(spec(tmp_path, HEAD + TEST + 'extension = "no"\n'))
    with pytest.raises(SpecError, match=r"either one \[test\] table or \[\[step\]\] tables"):
        load_spec(spec(tmp_path, HEAD + TEST + STEP))


def test_whole_float_counts_are_accepted(tmp_path):
    """steps = 1e3 is a float in TOML but a whole number: accepted as 1000."""
    sp = load_spec(spec(tmp_path, HEAD + TEST.replace("steps = 20", "steps = 1e3")))
    assert sp["test"][1]["steps"] == 1000 and isinstance(sp["test"][1]["steps"], int)


def test_every_lab_test_has_a_schema(tmp_path):
    """The [test] schema follows the lab functions' signatures (no hand-kept list)."""
    from hmicro.io.spec import _TESTS, _test_schema
    import inspect
    for name, f in _TESTS.items():
        keys = set(_test_schema(name)) - {"name"}
        params = {p for p, v in inspect.signature(f).parameters.items()
                  if p != "material" and v.kind is not inspect.Parameter.VAR_KEYWORD}
        assert keys == params, name


def test_run_errors_name_the_table_and_keep_the_cause(tmp_path):
    """A kernel error while running is a SpecError naming [material] and the parameter;
    the KernelError is its __cause__."""
    p = spec(tmp_path, HEAD + "alpha0 = 35\n[initial]\np0 = 200e3\n" + TEST)
    with pytest.raises(SpecError) as ei:
        run_spec(p)
    assert (ei.value.table, ei.value.key) == ("material", "alpha0")
    assert isinstance(ei.value.__cause__, hmicro.InitialStateError)


def test_examples_match_the_schema():
    ex = Path(__file__).resolve().parents[2] / "examples"
    files = sorted(ex.glob("*.toml"))
    assert files
    for f in files:
        if f.stem.startswith(("fit_", "sweep_")):
            continue        # `hmicro fit` / `hmicro sweep` specs: tests/fit/test_calibration.py
        load_spec(f)
