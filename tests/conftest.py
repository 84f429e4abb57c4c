import numpy as np
import pytest

import hmicro


def pytest_report_header(config):
    """Say up front whether the CalculiX tests will first build ccx (a minute or more)."""
    try:
        from hmicro.fe import calculix as C
        import os
        if os.environ.get("HMICRO_CCX"):
            return f"hmicro: CalculiX from HMICRO_CCX={os.environ['HMICRO_CCX']}"
        exe = C.cached_ccx()
    except Exception as exc:                      # the header must never fail the run
        return f"hmicro: CalculiX cache not checked ({exc})"
    if exe is None:
        return ("hmicro: no cached CalculiX build for this kernel: tests/hosts/test_calculix.py "
                "builds it first (about 70-90 s on 2 cores, then cached)")
    return f"hmicro: CalculiX build cached at {exe}"


@pytest.fixture(scope="session")
def table2():
    """Table 2 of the paper (SI), rg = 1 mm, 90 directions."""
    return hmicro.HModel.paper_table2()


def drained_biaxial_states(material, p0, axial_strain, steps, ntens=4):
    """Drive a point along a drained biaxial compression (lateral stress held by Newton)
    and yield the point after each increment. Test helper, independent of hmicro's driver."""
    point = hmicro.MaterialPoint(material, p0=p0, ntens=ntens)
    de1 = axial_strain/steps
    d2 = 0.0
    for _ in range(steps):
        for _it in range(40):
            deps = np.zeros(ntens)
            deps[0] = -de1
            deps[1] = d2
            stress, dd, statev = point.trial(deps)
            r = stress[1] + p0
            if abs(r) <= 1e-11*p0:
                break
            d2 -= r/dd[1, 1]
        point.set_state(stress, statev, point.strain + deps, dd)
        yield point


def fd_tangent(point, deps, h):
    """Central finite difference of the stress returned by one UMAT call (column j of the
    tangent from +-h on strain component j; the 2D model's out-of-plane column is skipped)."""
    n = point.ntens
    d = np.zeros((n, n))
    for j in range(n):
        if n == 4 and j == 2:
            continue  # the 2D model requires a zero out-of-plane strain increment
        e = np.zeros(n)
        e[j] = h
        sp, _, _ = point.trial(deps + e)
        sm, _, _ = point.trial(deps - e)
        d[:, j] = (sp - sm)/(2*h)
    return d


def loaded_point(material, p0=200e3, axial_strain=0.01, steps=100):
    """A point after a drained biaxial compression to `axial_strain` (sliding contacts)."""
    for point in drained_biaxial_states(material, p0, axial_strain, steps):  # noqa: B007
        pass
    return point


def load_testing_module():
    """hmicro._testing (test hooks, benchmark loops), built by `scripts/setup.sh test`
    (meson option -Dtesting=true). Without it the tests that need it are skipped, except in
    CI (CI or HMICRO_REQUIRE_TESTING set), where its absence is an error."""
    import os
    try:
        from hmicro import _testing
    except ImportError:
        if os.environ.get("CI") or os.environ.get("HMICRO_REQUIRE_TESTING"):
            raise
        pytest.skip("hmicro._testing not built: install with -Csetup-args=-Dtesting=true "
                    "(scripts/setup.sh test does)", allow_module_level=True)
    return _testing


#: the per-direction STATEV blocks of the H-model, in the kernel's order (cos alpha, sin alpha,
#: T1, l1, l2 of every hexagon)
HEXAGON_BLOCKS = ("COSA", "SINA", "T1", "L1", "L2")


def hexagon_state(point):
    """(5, ndir) array of the raw hexagon state of an H-model point, read by name from the
    material's STATEV layout (rows: cos, sin, T1, l1, l2)."""
    lay = point.material.layout
    return np.stack([point.statev[lay.block(b)] for b in HEXAGON_BLOCKS])


def rot_voigt_strain(e, beta):
    """Rotate an in-plane Voigt strain (11, 22, 33, 12 engineering) by beta."""
    c, s = np.cos(beta), np.sin(beta)
    r = np.array([[c, -s], [s, c]])
    t = np.array([[e[0], e[3]/2], [e[3]/2, e[1]]])
    tr = r @ t @ r.T
    return np.array([tr[0, 0], tr[1, 1], e[2], 2*tr[0, 1]])



def rot_voigt_stress(sv, beta):
    c, s = np.cos(beta), np.sin(beta)
    r = np.array([[c, -s], [s, c]])
    t = np.array([[sv[0], sv[3]], [sv[3], sv[1]]])
    tr = r @ t @ r.T
    return np.array([tr[0, 0], tr[1, 1], sv[2], tr[0, 1]])



def assert_tangent(point, deps, h=1e-8, rtol=1e-7):
    _, dd, _ = point.trial(deps)
    fd = fd_tangent(point, deps, h)
    cols = [j for j in range(point.ntens) if not (point.ntens == 4 and j == 2)]
    err = np.max(np.abs(dd[:, cols] - fd[:, cols]))/np.max(np.abs(dd[:, cols]))
    assert err <= rtol, f"max |DDSDDE - FD| / max |DDSDDE| = {err:.2e}"
    return dd
