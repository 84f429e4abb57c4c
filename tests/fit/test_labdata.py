"""Lab-data files (hmicro.read_lab_test, LabTest): the documented CSV layout, its round trip
with Result.to_csv, other readers (numpy, pandas), a laboratory's own export, and every bad
file named by file, line and column."""
import numpy as np
import pytest

import hmicro
from hmicro import LabDataError, LabTest, read_lab_test

P0 = 200e3


@pytest.fixture(scope="module")
def result():
    mat = hmicro.HModel.paper_table2(ndir=18)
    return hmicro.lab.drained_biaxial(mat, p0=P0, axial_strain=0.02, steps=20)


def test_result_csv_reads_back_as_a_lab_test(result, tmp_path):
    """Result.to_csv -> read_lab_test: the test kind, p0 and every series, exactly (repr)."""
    p = tmp_path / "r.csv"
    result.to_csv(p)
    t = read_lab_test(p)
    assert t.test == "drained_biaxial" and t.p0 == P0 and t.label == "r"
    assert t.conditions["extension"] is False
    for k in ("axial_strain", "q", "volumetric_strain", "p", "sigma2", "void_ratio"):
        np.testing.assert_array_equal(t[k], result[k])
    # and back to a Result, metadata included
    r = hmicro.Result.read_csv(p)
    assert r.meta == result.meta
    np.testing.assert_array_equal(r.stress, result.stress)


def test_numpy_and_pandas_read_the_csv(result, tmp_path):
    """No comma in a comment line and the header row first: numpy.genfromtxt(names=True,
    comments='#') and pandas.read_csv(comment='#') give the same columns and values."""
    p = tmp_path / "r.csv"
    result.to_csv(p)
    for line in p.read_text().splitlines():
        if line.startswith("#"):
            assert "," not in line
    a = np.genfromtxt(p, delimiter=",", names=True, comments="#")
    assert len(a) == len(result) and len(a.dtype.names) == len(result.scalar_names()) + 8
    np.testing.assert_array_equal(a["q_Pa"], result.q)
    pd = pytest.importorskip("pandas")
    df = pd.read_csv(p, comment="#")
    assert list(df.columns)[:2] == ["axial_strain [-]", "lateral_strain [-]"]
    np.testing.assert_array_equal(df["q [Pa]"].to_numpy(), result.q)


def test_units_are_converted_to_si(tmp_path):
    """kPa, MPa and % columns come back in Pa and as fractions; comment lines before the
    header (a lab's preamble) are read too."""
    p = tmp_path / "lab.csv"
    p.write_text("# my lab; sand B\n# test = drained_triaxial\n# p0 = 0.1 MPa\n"
                 "axial_strain [%],q [kPa],volumetric_strain [-],sigma3 [MPa]\n"
                 "0,0,0,0.1\n0.5,50,0.001,0.1\n1.0,80,0.0005,0.1\n")
    t = read_lab_test(p)
    assert t.p0 == pytest.approx(1e5) and t.test == "drained_triaxial"
    np.testing.assert_allclose(t["axial_strain"], [0, 0.005, 0.01])
    np.testing.assert_allclose(t["q"], [0, 5e4, 8e4])
    np.testing.assert_allclose(t["sigma3"], 1e5)
    assert t.units["q"] == "kPa"


def test_a_labs_own_export_loads_without_editing(tmp_path):
    """columns= maps the lab's headers (None drops one), test= and p0= give what the file
    lacks; a ';' separator is recognised."""
    p = tmp_path / "export.csv"
    p.write_text("Time (s);Axial strain (%);Deviator (kPa);Vol. strain (%)\n"
                 "0;0;0;0\n10;0.5;60;0.1\n20;1.0;90;0.05\n")
    t = read_lab_test(p, columns={"Time (s)": None, "Axial strain (%)": "axial_strain [%]",
                                  "Deviator (kPa)": "q [kPa]",
                                  "Vol. strain (%)": "volumetric_strain [%]"},
                      test="drained_biaxial", p0="100 kPa")
    assert t.names == ["axial_strain", "q", "volumetric_strain"]
    np.testing.assert_allclose(t["volumetric_strain"], [0, 1e-3, 5e-4])


def test_lab_test_to_csv_round_trip(tmp_path):
    """LabTest.to_csv in chosen units reads back to the same SI values."""
    lt = LabTest("undrained_biaxial", 1e5, {"axial_strain": [0, 0.01, 0.02],
                                            "q": [0, 5e4, 7e4], "p": [1e5, 9e4, 8.5e4]})
    p = tmp_path / "u.csv"
    lt.to_csv(p, units={"axial_strain": "%", "q": "kPa"})
    t = read_lab_test(p)
    assert t.test == "undrained_biaxial" and t.units["axial_strain"] == "%"
    for k in lt.data:
        np.testing.assert_allclose(t[k], lt[k], rtol=1e-15)


GOOD = "axial_strain [%],q [kPa],volumetric_strain [%]\n# test = drained_biaxial\n" \
       "# p0 = 100 kPa\n0,0,0\n0.5,50,0.1\n1.0,80,0.05\n"


@pytest.mark.parametrize("text, needles", [
    (GOOD.replace("q [kPa]", "deviator [kPa]"),
     ["line 1", "column 2", "unknown quantity 'deviator'", "columns="]),
    (GOOD.replace("q [kPa]", "q [ksi]"), ["line 1", "column 2", "unknown unit 'ksi'"]),
    (GOOD.replace("q [kPa]", "q"), ["line 1", "column 2", "needs a unit"]),
    (GOOD.replace("0.5,50,0.1", "0.5,,0.1"), ["line 5", "data row 2", "column 2", "empty"]),
    (GOOD.replace("0.5,50,0.1", "0.5,abc,0.1"), ["line 5", "column 2", "not a number: 'abc'"]),
    (GOOD.replace("1.0,80,0.05", "0.4,80,0.05"),
     ["line 6", "data row 3", "column 1", "must increase"]),
    (GOOD.replace("0,0,0\n", "0,30,0\n"), ["line 4", "column 2", "first row", "q ="]),
    (GOOD.replace("axial_strain [%],", "").replace("\n0,", "\n").replace("\n0.5,", "\n")
     .replace("\n1.0,", "\n"), ["needs the column axial_strain"]),
    (GOOD.replace("# test = drained_biaxial", "# test = triaxial"), ["unknown test 'triaxial'"]),
    (GOOD.replace("# p0 = 100 kPa\n", ""), ["no '# p0 = ...' line"]),
    (GOOD.replace("# p0 = 100 kPa", "# p0 = 100 bar"), ["line 3", "unknown stress unit 'bar'"]),
    ("axial_strain [%],q [kPa]\n# test = drained_biaxial\n# p0 = 100 kPa\n",
     ["no data rows"]),
    ("", ["no header row"]),
])
def test_bad_files_name_file_line_and_column(tmp_path, text, needles):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(LabDataError) as e:
        read_lab_test(p)
    msg = str(e.value)
    assert str(p) in msg
    for n in needles:
        assert n in msg, (n, msg)


def test_p0_that_disagrees_with_the_first_row(tmp_path):
    """A p column that does not start at p0 (2 % tolerance) is named."""
    p = tmp_path / "p.csv"
    p.write_text("axial_strain [-],q [kPa],p [kPa]\n# test = undrained_biaxial\n"
                 "# p0 = 100 kPa\n0,0,150\n0.01,40,140\n")
    with pytest.raises(LabDataError, match=r"line 4 \(data row 1\), column 3 'p \[kPa\]'.*p0"):
        read_lab_test(p)
    assert read_lab_test(p, p0=150e3).p0 == 150e3


def test_missing_file_is_a_lab_data_error(tmp_path):
    with pytest.raises(LabDataError, match="cannot read"):
        read_lab_test(tmp_path / "nope.csv")
