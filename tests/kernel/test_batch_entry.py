"""The C batch entry hmicro_update_batch updates every point exactly as one hmicro_update call
would: bit for bit, refusals included (status per point, that point's stress and state left
as they came), for both models and many points (the size at which a host would use it)."""
import numpy as np
import pytest

import hmicro
from conftest import loaded_point, load_testing_module

_testing = load_testing_module()


def points(mat, ntens, npt, rng):
    """npt copies of a loaded point with different increments, a few of them refused."""
    if ntens == 4:
        p = loaded_point(mat, axial_strain=0.005, steps=20)
        scale = 1e-4
    else:
        p = hmicro.MaterialPoint(mat, ntens=6)
        for _ in range(5):
            p.update(np.array([-1e-3, 4e-4, 4e-4, 0, 0, 0]))
        scale = 1e-4
    stress = np.repeat(p.stress[:, None], npt, axis=1)
    statev = np.repeat(p.statev[:, None], npt, axis=1)
    dstran = scale*rng.uniform(-1, 1, (ntens, npt))
    if ntens == 4:
        dstran[2] = 0.0              # plane strain
    dstran[:, 3] = np.nan            # refused: not finite
    dstran[:, 7] = 1.0               # refused: above DE_MAX
    statev[8, 11] = np.nan           # refused: corrupt state
    return (np.asfortranarray(stress), np.asfortranarray(statev), np.asfortranarray(dstran),
            np.ascontiguousarray(mat.props))


@pytest.mark.parametrize("model", ["hmodel", "microdir"])
def test_batch_is_bit_identical_to_single_calls(model):
    """64 points: stress, STATEV, DDSDDE and status of the batch equal those of single calls bit
    for bit; the refused points come back unchanged with a non-zero status, the others change."""
    rng = np.random.default_rng(12)
    if model == "hmodel":
        mat, ntens = hmicro.HModel.paper_table2(), 4
    else:
        mat, ntens = hmicro.MicroDirectional.paper_table1(ndir=43, theta_e=32.0), 6
    stress, statev, dstran, props = points(mat, ntens, 64, rng)
    bst, bsv, bdd, bstat, sst, ssv, sdd, sstat = _testing.hm_batch_compare(stress, statev,
                                                                           dstran, props)
    assert np.array_equal(bstat, sstat)
    refused = np.flatnonzero(bstat != 0)
    assert set(refused) == {3, 7, 11}
    for b, s in ((bst, sst), (bsv, ssv), (bdd, sdd)):
        assert np.array_equal(b.view(np.uint64), s.view(np.uint64))
    assert np.array_equal(bst[:, refused].view(np.uint64), stress[:, refused].view(np.uint64))
    assert np.array_equal(bsv[:, refused].view(np.uint64), statev[:, refused].view(np.uint64))
    ok = np.flatnonzero(bstat == 0)
    assert np.all(np.any(bst[:, ok] != stress[:, ok], axis=0))
