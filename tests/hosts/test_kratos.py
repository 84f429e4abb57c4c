"""Kratos Multiphysics GeoMechanicsApplication (pip, 10.4.4) running the kernel through its
UMAT laws (libhmicro_kratos, Kratos' shear order) and its PLAXIS-format UDSM laws
(libhmicro_umat, User_Mod): the four problems of the geotechnical-FE issue.

1. one element, every displacement prescribed (oedometric compression then simple shear;
   and a 3D hexahedron with a yz shear): the stresses equal MaterialPoint replaying the
   strains Kratos computed, through the UMAT and through the UDSM;
2. a drained biaxial specimen with a uniform initial stress: its axial curve lies on
   hmicro.lab.drained_biaxial before the peak;
3. the strip footing (K0 stage, then the footing pushed until the load levels off) beside the
   classical bearing capacity with the model's own peak friction angle;
4. the same footing through the UDSM gives the curve of the UMAT.

Each run is a child Python process (hmicro.fe.kratos.run): about 1 s for problems 1 and 2,
about 10 s for each footing (63 elements, 40 steps). Skipped, with the reason, only when Kratos
is not installed (scripts/setup.sh test installs it), unless HMICRO_REQUIRE_KRATOS=1 (CI),
where that is an error."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import hmicro
from hmicro.fe import kratos as K

_reason = K.available()
if _reason is not None and os.environ.get("HMICRO_REQUIRE_KRATOS") == "1":
    raise RuntimeError(f"HMICRO_REQUIRE_KRATOS=1 but {_reason}")
needs_kratos = pytest.mark.skipif(_reason is not None, reason=str(_reason))

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples" / "kratos"
TABLE2 = hmicro.HModel.paper_table2()
MICRO = hmicro.MicroDirectional.paper_table1(ndir=73)
P = K.KRATOS_TO_UMAT


def replay(mat, strain_kratos, ntens=6, header=False):
    """MaterialPoint (from P0) driven by the total strains of one integration point
    (Kratos' order) -> stresses in Kratos' order (and the STATEV header after each step)."""
    n = strain_kratos.shape[-1]
    mp = hmicro.MaterialPoint(mat, ntens=ntens)
    nhead = len(mat.layout.header)
    prev = np.zeros(ntens)
    out, heads = [], []
    for e in strain_kratos:
        e6 = np.zeros(ntens)
        if n == 4:
            e6[:4] = e
        else:
            e6 = e[P]
        s, _ = mp.update(e6 - prev)
        prev = e6
        out.append(s[:4] if n == 4 else s[P])
        heads.append(mp.statev[:nhead].copy())
    return (np.array(out), np.array(heads)) if header else np.array(out)


# ------------------------------------------------------------------------- problem 1 --
@needs_kratos
@pytest.mark.parametrize("interface", ["umat", "udsm"])
def test_single_element_2d(tmp_path, interface):
    """Oedometric compression to eps_yy = -0.4 % then simple shear to gamma_xy = 1 %, 10 + 10
    steps, every DOF prescribed: Kratos' strains are the prescribed ones (1e-12) and its
    stresses at the four points equal MaterialPoint's on the same strains to 1e-6 relative
    (one kernel: round-off only is expected)."""
    case = K.single_element(TABLE2, tmp_path, interface, steps=10)
    r = K.run(tmp_path)
    assert r.stress.shape == (20, 1, 4, 4)
    np.testing.assert_allclose(r.strain[:, 0, 0], case["strain"], rtol=0, atol=1e-12)
    scale = np.abs(r.stress).max()
    for g in range(4):
        ref, head = replay(TABLE2, r.strain[:, 0, g], header=True)
        np.testing.assert_allclose(r.stress[:, 0, g], ref, rtol=0, atol=1e-6*scale)
        # the STATEV header Kratos keeps (INIT, MODEL, NDIR, VOID_RATIO, FRAC_SLIDE, ...) is
        # the kernel's on the same strains
        np.testing.assert_allclose(r.statev[:, 0, g], head, rtol=1e-9, atol=1e-12)
    assert np.all(r.statev[:, 0, :, 0] == 1.0) and np.all(r.statev[:, 0, :, 2] == TABLE2.ndir)
    # the path is not trivial: shear stress built up, the first call started from P0
    assert r.stress[-1, 0, 0, 3] > 0.2*TABLE2.p0
    assert r.stress[0, 0, 0, 0] < -TABLE2.p0


@needs_kratos
@pytest.mark.parametrize("interface", ["umat", "udsm"])
def test_single_element_3d_shear_order(tmp_path, interface):
    """A hexahedron of the microdirectional model (NDIR 73): oedometric compression along y
    then a yz shear. Kratos carries yz in its 5th slot, the UMAT 23 in its 6th: through
    libhmicro_kratos (UMAT) and User_Mod (UDSM) the stresses equal MaterialPoint's on the
    same strains to 1e-6; replaying with 13 and 23 confused is off by more than 5 %."""
    K.single_element_3d(MICRO, tmp_path, interface)
    r = K.run(tmp_path)
    scale = np.abs(r.stress).max()
    for g in range(8):
        ref = replay(MICRO, r.strain[:, 0, g])
        np.testing.assert_allclose(r.stress[:, 0, g], ref, rtol=0, atol=1e-6*scale)
    assert abs(r.stress[-1, 0, 0, 4]) > 0.1*abs(r.stress[-1, 0, 0, 1])   # yz answered
    # the order matters in this anisotropic state: the wrong one gives another stress
    mp = hmicro.MaterialPoint(MICRO, ntens=6)
    prev, worst = np.zeros(6), 0.0
    for k, e in enumerate(r.strain[:, 0, 0]):
        s, _ = mp.update(e - prev)          # Kratos' order taken as the UMAT's
        prev = e
        worst = max(worst, np.abs(s[P] - r.stress[k, 0, 0]).max()/scale)
    assert worst > 0.05


# ------------------------------------------------------------------------- problem 2 --
@needs_kratos
def test_biaxial_specimen_on_the_lab_curve(tmp_path):
    """A 2 x 4 element quarter specimen, initial stress -200 kPa everywhere (Kratos'
    ApplyInitialUniformStressField, from which the UMAT's first call builds the state),
    lateral pressure 200 kPa, axial strain to 3 % in 60 steps: the axial stress from the top
    reactions lies on hmicro.lab.drained_biaxial (the same 60 increments) to 1e-4 of the peak
    before the peak, and the lateral stress stays at 200 kPa at every point."""
    p0 = TABLE2.p0
    case = K.biaxial(TABLE2, tmp_path, p0, "umat", axial_strain=0.03, steps=60)
    r = K.run(tmp_path)
    top = np.where(np.abs(r.nodes[:, 1] - case["height"]) < 1e-9)[0]
    s_ax = -r.reaction[:, top, 1].sum(axis=1)/case["width"]
    e_ax = -r.displacement[:, top[0], 1]/case["height"]
    ref = hmicro.lab.drained_biaxial(TABLE2, p0=p0, axial_strain=0.03, steps=60)
    ea, s1 = ref.data["axial_strain"], ref.data["sigma1"]
    ipk = int(np.argmax(s1))
    assert 0.005 < ea[ipk] < 0.03                     # the peak is inside the run
    before = e_ax < ea[ipk]
    assert before.sum() >= 20
    np.testing.assert_allclose(s_ax[before], np.interp(e_ax[before], ea, s1),
                               rtol=0, atol=1e-4*s1[ipk])
    np.testing.assert_allclose(r.stress[:, :, :, 0], -p0, rtol=1e-5)


@needs_kratos
def test_refusal_under_displacement_control_is_reported(tmp_path):
    """Kratos passes no PNEWDT. With DE_MAX = 3e-4 below the 5e-4 axial increment of every
    step, every point refuses: STRESS and STATEV stay as they came in (200 kPa), which leaves
    a displacement-controlled homogeneous specimen in equilibrium, so Kratos accepts the step.
    The kernel's message (naming DE_MAX and the missing PNEWDT) is then the only signal, and
    hmicro.fe.kratos.run turns it into a KratosError; no crash, no NaN."""
    mat = hmicro.HModel.paper_table2(de_max=3e-4)
    K.biaxial(mat, tmp_path, mat.p0, "umat", axial_strain=0.01, steps=20)
    with pytest.raises(K.KratosError, match="DE_MAX"):
        K.run(tmp_path)
    r = K.run(tmp_path, check_messages=False)
    refusals = [ln for ln in r.log.splitlines() if ln.startswith("hmicro UMAT error")]
    assert refusals and all("DE_MAX" in ln and "no PNEWDT" in ln for ln in refusals)
    assert np.all(np.isfinite(r.stress))
    np.testing.assert_allclose(r.stress[:, :, :, :2], -mat.p0, rtol=1e-12)


@needs_kratos
def test_refusal_under_load_control_is_a_non_converged_step(tmp_path):
    """Under load control (the axial stress raised from 200 to 350 kPa by a LINE_LOAD in 10
    steps) with DE_MAX = 1e-4, the last steps ask for more: the UMAT refuses (message, stress
    and state unchanged, the zero-increment tangent as DDSDDE), the residual stays, the step
    does not converge, and Kratos halves it. The run finishes with more steps than planned, on
    the laboratory curve (1e-3 of the stress), no crash, no NaN."""
    mat = hmicro.HModel.paper_table2(de_max=1e-4)
    case = K.biaxial(mat, tmp_path, mat.p0, "umat", steps=10, axial_stress=350e3)
    r = K.run(tmp_path, check_messages=False)
    refusals = [ln for ln in r.log.splitlines() if ln.startswith("hmicro UMAT error")]
    assert refusals and all("DE_MAX" in ln and "no PNEWDT" in ln for ln in refusals)
    assert len(r.time) > 10 and np.isclose(r.time[-1], 1.0)
    assert np.all(np.isfinite(r.stress))
    s_ax = -r.stress[:, :, :, 1].mean(axis=(1, 2))
    np.testing.assert_allclose(s_ax, 200e3 + 150e3*r.time, rtol=1e-6)     # the load
    top = np.where(np.abs(r.nodes[:, 1] - case["height"]) < 1e-9)[0]
    e_ax = -r.displacement[:, top[0], 1]/case["height"]
    ref = hmicro.lab.drained_biaxial(hmicro.HModel.paper_table2(), p0=mat.p0,
                                     axial_strain=0.002, steps=400)
    np.testing.assert_allclose(s_ax, np.interp(e_ax, ref.data["axial_strain"],
                                               ref.data["sigma1"]), rtol=1e-3)


# --------------------------------------------------------------------- problems 3, 4 --
@pytest.fixture(scope="module")
def footings(tmp_path_factory):
    out = tmp_path_factory.mktemp("footing")
    # the UMAT footing from the decks of examples/kratos (what run_footing.py runs), the UDSM
    # one from decks written afresh
    umat = K.run_footing(out, decks=EXAMPLES / "footing_umat", plot=True)
    udsm = K.run_footing(out, interface="udsm", plot=False)
    return out, umat, udsm


@needs_kratos
def test_footing_k0_stage(footings):
    """After the K0 stage (Kratos' elastic law, gravity, surcharge q0 = 20 kPa, K0
    procedure with K0 = 0.98) sigma_yy = -(q0 + gamma depth) and sigma_xx = K0 sigma_yy at
    every point: the state the UMAT's first call starts from."""
    out, _, _ = footings
    z = np.load(out / "footing_umat" / "result.npz")
    st = z["stress"][z["stage"] == 1][-1]
    yc = z["nodes"][z["elements"] - 1][:, :, 1].mean(axis=1)
    np.testing.assert_allclose(st[:, :, 1].mean(axis=1), -(20e3 + 1800*9.81*(-yc)), rtol=1e-9)
    np.testing.assert_allclose(st[:, :, 0]/st[:, :, 1], 0.98, rtol=1e-12)


@needs_kratos
def test_footing_limit_load(footings):
    """Problem 3: the load rises, peaks and falls (the sand softens after its peak), so a
    limit load is defined; it lies between the classical values q0 N_q + gamma B N_gamma / 2
    with the model's own peak friction angle (drained biaxial at the initial mean stress a
    half-width below the footing) and Brinch Hansen's or Vesic's N_gamma, within 20 %
    either side (a coarse mesh and a softening, dilatant material: docs/hosts/kratos.md)."""
    out, s, _ = footings
    q = np.asarray(s["curve"]["pressure"])
    ipk = int(np.argmax(q))
    assert 0 < ipk < len(q) - 3                 # peaked inside the run
    assert q[-1] < 0.95*q[ipk]                  # and fell after the peak
    assert 30.0 < s["phi_peak"] < 40.0
    c = s["classical"]
    assert 0.8*c["q_hansen"] < s["q_peak"] < 1.2*c["q_vesic"]
    assert (out / "footing_umat.png").stat().st_size > 20_000
    assert (out / "footing_curve_umat.csv").is_file()


@needs_kratos
def test_footing_udsm_equals_umat(footings):
    """Problem 4: the footing through User_Mod (PLAXIS conventions, IDTask 1-5) gives the
    UMAT's load-settlement curve to solver tolerance (1e-5 of the peak)."""
    _, umat, udsm = footings
    qa, qb = np.asarray(umat["curve"]["pressure"]), np.asarray(udsm["curve"]["pressure"])
    np.testing.assert_allclose(np.asarray(udsm["curve"]["settlement"]),
                               np.asarray(umat["curve"]["settlement"]), rtol=0, atol=1e-12)
    np.testing.assert_allclose(qb, qa, rtol=0, atol=1e-5*qa.max())


@pytest.mark.parametrize("interface", ["umat", "udsm"])
def test_example_decks_are_current(tmp_path, interface):
    """examples/kratos/footing_{umat,udsm} are what `hmicro kratos decks` writes today."""
    lib = "./libhmicro_kratos.so" if interface == "umat" else "./libhmicro_umat.so"
    K.write_footing_decks(tmp_path, interface, lib)
    deck = EXAMPLES / f"footing_{interface}"
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == sorted(p.name for p in deck.iterdir())
    for name in names:
        assert (tmp_path / name).read_text() == (deck / name).read_text(), name


# ---------------------------------------------------------- the footing's initial stresses --
@pytest.mark.parametrize("k0", [0.97, 0.98, 1.0, 1.03])
def test_k0_initial_stresses_admissible(k0):
    """Every geostatic stress sigma_h = K0 sigma_v of the footing's range (15-300 kPa) with
    0.97 <= K0 <= 1.03 builds a state for Table 2 (its admissible K0 range at ALPHA0 = 42.8
    deg is about [0.969, 1.04]). Before the overlap fixed point of hex_init settled at
    round-off, about 1 % of such stresses, isotropic ones included, were refused."""
    for sv in np.linspace(15e3, 300e3, 400):
        hmicro.MaterialPoint(TABLE2, stress=[-k0*sv, -sv, -k0*sv, 0.0])


def test_plaxis_page_carries_the_kernels_tables():
    """docs/hosts/plaxis.md embeds the PROPS/STATEV tables `hmicro layout --markdown` prints
    from the kernel, and the microdirectional PROPS names and units, unchanged."""
    import contextlib
    import io
    from hmicro.cli import main
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        main(["layout", "--markdown"])
    lay = buf.getvalue()
    block = lay[lay.index("### PROPS"):lay.index("Units: any consistent")].rstrip()
    text = (ROOT / "docs" / "hosts" / "plaxis.md").read_text()
    assert block in text
    for i, (name, unit, desc) in enumerate(MICRO.prop_table(), start=1):
        assert f"| {i} | {name} | {unit} | {desc} |" in text


def test_cli_decks_and_mistakes(tmp_path, capsys):
    """`hmicro kratos decks` writes the footing decks; a step count or a settlement out of
    range is one line on stderr and exit status 2."""
    from hmicro.cli import main
    assert main(["kratos", "decks", "--output", str(tmp_path / "d")]) == 0
    assert (tmp_path / "d" / "ProjectParameters_stage2.json").is_file()
    capsys.readouterr()
    assert main(["kratos", "footing", "--steps", "0", "--output", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--steps 0" in err
    assert main(["kratos", "footing", "--settlement", "-1", "--output", str(tmp_path)]) == 2
    assert "settlement" in capsys.readouterr().err
