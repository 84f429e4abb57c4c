"""The kernel's numbers are pinned: UMAT outputs on a fixed set of strain paths (Table 2
H-model at three increment sizes, the microdirectional model with and without the cone) equal
the stored outputs of tests/data/reference_paths.npz to 1e-13 relative (made by
tools/make_reference_paths.py; regenerated only for a deliberate change of the physics).
A refactoring or a speed change keeps them; bit identity is reported, not required."""
import importlib.util
from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).resolve().parents[1] / "data" / "reference_paths.npz"
_spec = importlib.util.spec_from_file_location(
    "make_reference_paths", Path(__file__).resolve().parents[2] / "tools" / "make_reference_paths.py")
gen = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(gen)

PATHS = gen.paths()


@pytest.mark.parametrize("name,material,ntens,incs", PATHS, ids=[p[0] for p in PATHS])
def test_outputs_match_stored(name, material, ntens, incs, record_property):
    ref = np.load(DATA)
    s, st, dd = gen.run(material, ntens, incs)
    identical = True
    for key, new in (("stress", s), ("statev", st), ("ddsdde", dd)):
        old = ref[f"{name}/{key}"]
        assert new.shape == old.shape
        # relative to each entry, with a floor of 1e-3 of the largest entry of its row for
        # entries that are zero or nearly so
        row = np.max(np.abs(old.reshape(old.shape[0], -1)), axis=1)
        row = row.reshape((-1,) + (1,)*(old.ndim - 1))
        err = np.abs(new - old)/np.maximum(np.abs(old), 1e-3*row)
        assert err.max() <= 1e-13, f"{key}: {err.max():.3e} relative"
        identical &= bool(np.array_equal(new, old))
    record_property("bit_identical", identical)
