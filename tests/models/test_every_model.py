"""The topic tests of the model contract, for every model of the kernel's registry (MODEL = 0
elasticity, 1 the H-model, 2 the microdirectional model): an exact isotropic initial state,
DDSDDE equal to the finite difference of the update, invariance under a rotation of the
loading frame that maps the model's directions onto themselves, an increment split by the
kernel into sub-increments equal to the same sub-increments given by the host, and refusals
that name the entry and leave STRESS and STATEV as they came in.

The model-specific versions (more states, regimes and tolerances) live beside each model's own
tests; these hold the contract itself, so a new model of the registry must be added to MODELS
(test_every_registered_model_is_tested fails otherwise).
"""
import numpy as np
import pytest

import hmicro
from hmicro.kernel import api as K
from conftest import fd_tangent

P0 = 100e3


def _materials(**kw):
    return {
        0: hmicro.Elastic(E=50e6, nu=0.25, p0=P0),
        1: hmicro.HModel.paper_table2(ndir=36, p0=P0, **kw),
        2: hmicro.MicroDirectional.paper_table1(ndir=43, p0=P0, **kw),
    }


MODELS = _materials()
#: a loading increment per model's natural NTENS (tension positive): compression with shear
LOAD = {4: np.array([-1e-4, 4e-5, 0.0, 3e-5]),
        6: np.array([-1e-4, 4e-5, 2e-5, 3e-5, -1e-5, 2e-5])}
#: relative tolerance of DDSDDE against the central finite difference (h = 1e-8): the model
#: pages' own tangent tests use these
TANGENT_RTOL = {0: 1e-8, 1: 1e-7, 2: 1e-6}


def loaded(mat, n=20):
    """A point after n loading increments from the isotropic state at P0."""
    pt = hmicro.MaterialPoint(mat)
    for _ in range(n):
        pt.update(LOAD[mat.ntens])
    return pt


def test_every_registered_model_is_tested():
    """MODELS covers the registry (hm_model_info): a new model gets these tests."""
    assert set(K.models()) == set(MODELS)
    for model, mat in MODELS.items():
        assert mat.model == model
        assert isinstance(mat, hmicro.Material)


@pytest.mark.parametrize("model", sorted(MODELS))
def test_isotropic_initial_state_is_exact(model):
    """From STRESS = 0 with P0 in PROPS the first call starts from sigma = -P0 I (tension
    positive) to round-off (1e-11 P0: the granular models' forces come from overlaps of about
    3e-4 of the grain size, so 1e-16 on a length is 4e-13 on a force), whatever the model and
    its directions."""
    mat = MODELS[model]
    pt = hmicro.MaterialPoint(mat)
    n = mat.ntens
    expect = np.zeros(n)
    expect[:3] = -P0
    np.testing.assert_allclose(pt.stress, expect, rtol=0, atol=1e-11*P0)
    # the header of the contract: INIT, MODEL, NDIR
    lay = mat.layout
    assert [pt.statev[lay.index(k)] for k in ("INIT", "MODEL", "NDIR")] == [1.0, model, mat.ndir]


@pytest.mark.parametrize("model", sorted(MODELS))
def test_ddsdde_equals_the_finite_difference_of_the_update(model):
    """DDSDDE is the derivative of the stress the call returns (central differences,
    h = 1e-8), from a loaded state, to the model's tolerance."""
    mat = MODELS[model]
    pt = loaded(mat)
    deps = 0.5*LOAD[mat.ntens]
    _, dd, _ = pt.trial(deps)
    fd = fd_tangent(pt, deps, 1e-8)
    cols = [j for j in range(mat.ntens) if not (mat.ntens == 4 and j == 2)]
    err = np.max(np.abs(dd[:, cols] - fd[:, cols]))/np.max(np.abs(dd[:, cols]))
    assert err <= TANGENT_RTOL[model], f"max |DDSDDE - FD| / max |DDSDDE| = {err:.2e}"


def _rotation(beta):
    c, s = np.cos(beta), np.sin(beta)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _to_tensor(v, shear):
    """Voigt (11, 22, 33, 12[, 13, 23]) to a 3x3 tensor; shear = 0.5 for engineering strains."""
    v = np.r_[v, np.zeros(6 - len(v))]
    return np.array([[v[0], shear*v[3], shear*v[4]],
                     [shear*v[3], v[1], shear*v[5]],
                     [shear*v[4], shear*v[5], v[2]]])


def _to_voigt(t, n, shear):
    v = np.array([t[0, 0], t[1, 1], t[2, 2], t[0, 1]/shear, t[0, 2]/shear, t[1, 2]/shear])
    return v[:n]


#: a rotation about axis 3 that maps each model's directions onto themselves: any angle for
#: elasticity, pi/ndir steps on the H-model's circle, a quarter turn for the half-sphere rules
#: (Lebedev rules have the symmetry of the octahedron)
SYMMETRY = {0: 0.3712, 1: 5*np.pi/36, 2: np.pi/2}


@pytest.mark.parametrize("model", sorted(MODELS))
def test_rotating_the_loading_frame_rotates_the_stress(model):
    """The same path in a frame rotated by a symmetry of the direction set gives the rotated
    stress to round-off (1e-9 of the largest component)."""
    mat = MODELS[model]
    n = mat.ntens
    beta = SYMMETRY[model]
    r = _rotation(beta)
    d0 = LOAD[n]
    d1 = _to_voigt(r @ _to_tensor(d0, 0.5) @ r.T, n, 0.5)
    a, b = hmicro.MaterialPoint(mat), hmicro.MaterialPoint(mat)
    for _ in range(30):
        a.update(d0)
        b.update(d1)
    want = _to_voigt(r @ _to_tensor(a.stress, 1.0) @ r.T, n, 1.0)
    np.testing.assert_allclose(b.stress, want, rtol=0, atol=1e-9*np.max(np.abs(a.stress)))


@pytest.mark.parametrize("model", sorted(MODELS))
def test_kernel_sub_increments_equal_host_increments(model):
    """One call with an increment the kernel splits into 4 equal sub-increments (DE_SUB) gives
    the stress of 4 host calls with those sub-increments, to round-off (1e-11 relative): the
    increment size is the sub-increment size, whoever makes it. (Elasticity is exact for any
    increment.)"""
    deps = 4*LOAD[6 if model != 1 else 4]
    # the sub-increment count is the largest principal magnitude over DE_SUB, rounded up
    emax = np.max(np.abs(np.linalg.eigvalsh(_to_tensor(deps, 0.5))))
    kw = {} if model == 0 else {"de_sub": float(emax)/4*(1 + 1e-6)}
    mat = _materials(**kw)[model] if kw else MODELS[model]
    one, four = loaded(mat, 5), loaded(mat, 5)
    one.update(deps)
    for _ in range(4):
        four.update(deps/4)
    if model != 0:
        assert one.nsub == 4, one.nsub
    err = np.max(np.abs(one.stress - four.stress))/np.max(np.abs(four.stress))
    assert err <= 1e-11, f"relative difference {err:.2e}"


@pytest.mark.parametrize("model", sorted(MODELS))
def test_a_bad_entry_is_named_with_its_range(model):
    """Every PROPS entry but MODEL, set to NaN, is refused with a message that names it
    (PROPS(i) = NAME) and says what range works."""
    mat = MODELS[model]
    for i, name in enumerate(mat.layout.prop_names):
        if name == "MODEL" or i >= len(mat.props):
            continue
        props = mat.props.copy()
        props[i] = np.nan
        with pytest.raises(hmicro.ConfigurationError) as exc:
            K.nstatv_for(props)
        msg = str(exc.value)
        assert f"PROPS({i + 1}) = {name} = NaN" in msg and "must be" in msg, msg


@pytest.mark.parametrize("model", sorted(MODELS))
def test_refused_calls_leave_stress_and_state_as_they_came(model):
    """A refused call (NaN strain, too few STATEV) changes no bit of STRESS and STATEV, and
    the message says why."""
    mat = MODELS[model]
    pt = loaded(mat, 3)
    n = mat.ntens
    for deps, nstatv, status_name in ((np.full(n, np.nan), mat.nstatv, "NONFINITE_STRAIN"),
                                      (LOAD[n], mat.nstatv - 1, "NSTATV")):
        stress = pt.stress.copy()
        statev = pt.statev[:nstatv].copy()
        s0, v0 = stress.copy(), statev.copy()
        status, info = _update(stress, statev, deps, mat.props, n)
        assert K.status_info(status)[0] == status_name
        assert stress.tobytes() == s0.tobytes() and statev.tobytes() == v0.tobytes()
        assert K.message(status, info, mat.props)


def _update(stress, statev, deps, props, n):
    """One UMAT call in place through the f2py layer: (status, info)."""
    from hmicro import _kernel
    _ddsdde, _nsub, status, info = _kernel.hm_update(stress, statev, np.asarray(deps, float),
                                                     props, 3, n - 3)
    return status, info


def test_unknown_model_lists_the_registry():
    """A model id not in the registry is refused, and the message lists every model there is."""
    props = np.r_[7.0, MODELS[1].props[1:]]
    with pytest.raises(hmicro.ConfigurationError) as exc:
        K.nstatv_for(props)
    for model, title in K.models().items():
        assert f"{model} = {title}" in str(exc.value)
