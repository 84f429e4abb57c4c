"""Driver, step and lab-test options (issue 10, item 7): every option is checked for type and
range with a message naming it and the range allowed (OptionError, a ValueError), and the
driver never records an unconverged increment as converged."""
from __future__ import annotations

import numpy as np
import pytest

import hmicro
from hmicro import Driver, OptionError, Step, lab

P0 = 200e3


@pytest.fixture(scope="module")
def mat():
    return hmicro.HModel.paper_table2(ndir=36)


@pytest.mark.parametrize("max_iter", [0, -1])
def test_max_iter_below_one_is_refused(mat, max_iter):
    """Issue 10: max_iter = 0 (or negative) ran one Newton iteration and recorded the
    increment whatever its residual: the lateral stress of the drained biaxial test drifted
    from its 200 kPa target (to 227 kPa in the issue's run, 204 kPa for Table 2 at 1000
    increments on this build). Now refused up front, naming the option and the range."""
    with pytest.raises(OptionError, match=r"max_iter: .* a whole number from 1 to 1,000"):
        lab.drained_biaxial(mat, p0=P0, axial_strain=0.10, steps=1000, max_iter=max_iter)
    with pytest.raises(ValueError, match="max_iter"):
        Driver(mat, p0=P0, max_iter=max_iter)


def test_recorded_increments_meet_their_stress_targets(mat):
    """Every recorded increment has its lateral stress within the tolerance of 200 kPa
    (tol * the stress scale at the start of the step, 2 Pa here), with the default options
    and with the fewest iterations that converge here (2)."""
    tol = 1e-5
    for max_iter in (2, 25):
        r = lab.drained_biaxial(mat, p0=P0, axial_strain=0.05, steps=200, max_iter=max_iter,
                                tol=tol)
        assert np.all(r.iterations[1:] <= max_iter)
        assert np.max(np.abs(r.sigma2 - P0)) <= tol*P0


def test_an_unconverged_increment_is_never_recorded(mat):
    """Forcing max_iter = 0 past the option check: the kernel's point driver then makes one
    evaluation per increment and reports it unconverged unless its stress residual is already
    within tol (it used to record such increments as converged: the lateral stress drifted to
    227 kPa against 200). Either the run fails with DriverError, or every recorded increment
    holds its stress target to the driver's tolerance."""
    d = Driver(mat, p0=P0)
    d.max_iter = 0                          # bypass the check on purpose
    try:
        r = d.run([Step("ESE", (0.10, P0, 0.0), 1000)])
    except hmicro.DriverError:
        return
    lateral = np.asarray(r.sigma2 if hasattr(r, "sigma2") else r.stress[:, 1])
    assert np.max(np.abs(np.abs(lateral) - P0)) <= 1e-4*P0


@pytest.mark.parametrize("opt,value,match", [
    ("tol", -1e-5, r"tol: .* > 0 and < 1"),
    ("tol", 0.0, r"tol: .* > 0 and < 1"),
    ("tol", float("nan"), r"tol: .* > 0 and < 1"),
    ("tol", 1.0, r"tol: .* > 0 and < 1"),
    ("tol", "1e-5", r"tol: '1e-5' is not a number"),
    ("max_iter", 2.5, r"max_iter: 2.5 is not a whole number"),
    ("max_iter", 10**6, r"max_iter: .* from 1 to 1,000"),
    ("max_cutbacks", -1, r"max_cutbacks: .* from 0 to 60"),
    ("max_cutbacks", 61, r"max_cutbacks: .* from 0 to 60"),
    ("progress", "yes", r"progress: 'yes' is not a boolean; true or false"),
])
def test_driver_options_are_checked(mat, opt, value, match):
    with pytest.raises(OptionError, match=match):
        Driver(mat, p0=P0, **{opt: value})


@pytest.mark.parametrize("kw,match", [
    (dict(increments=10.7), r"increments: 10.7 is not a whole number"),
    (dict(increments=0), r"increments: 0 is out of range; a whole number from 1"),
    (dict(increments=True), r"increments: True is not a number"),
    (dict(increments=10**12), r"increments: .* to 1,000,000"),
    (dict(isochoric="yes", control="EFE"), r"isochoric: 'yes' is not a boolean"),
    (dict(relative=1), r"relative: 1 is not a boolean"),
])
def test_step_fields_are_checked(kw, match):
    args = dict(control="ESE", target=(0.01, P0, 0.0))
    args.update(kw)
    with pytest.raises(OptionError, match=match):
        Step(**args)


def test_whole_floats_are_whole_numbers():
    """1e3 (a float in TOML and on the command line) is 1000 increments; 10.7 is not."""
    assert Step("ESE", (0.01, P0, 0.0), 1e3).increments == 1000


def test_run_length_is_bounded_before_any_allocation(mat):
    """Issue 10: 1e8 increments ran for minutes and 1e12 asked numpy for 29 TiB. One run is
    at most 10^6 increments (all steps together); more is refused before the records are
    allocated, and the lab tests check their counts by name."""
    steps = [Step("ESE", (0.01, P0, 0.0), 600_000), Step("ESE", (0.02, P0, 0.0), 600_000)]
    with pytest.raises(OptionError, match=r"1,200,000 increments in 2 step\(s\) is too many"):
        Driver(mat, p0=P0).run(steps)
    with pytest.raises(OptionError, match=r"steps: .* from 1 to 1,000,000"):
        lab.drained_biaxial(mat, p0=P0, steps=10**12)
    with pytest.raises(OptionError, match=r"cycles: .* out of range"):
        lab.cyclic(mat, p0=P0, cycles=10**8)
    with pytest.raises(OptionError, match=r"steps_per_cycle: 10.5 is not a whole number"):
        lab.cyclic(mat, p0=P0, steps_per_cycle=10.5)


@pytest.mark.parametrize("p0", [0.0, -200e3, float("inf"), "200e3"])
def test_lab_p0_is_checked(mat, p0):
    with pytest.raises(OptionError, match=r"p0: .*; a confining pressure > 0"):
        lab.drained_biaxial(mat, p0=p0, axial_strain=0.01, steps=10)
