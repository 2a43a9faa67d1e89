"""The flexible link's notch on the hub torque and its low-pass prefilter on the reference
(docs/flexible_link.md, "Notch and low-pass prefilter"), checked against scipy's filters."""

import math

import numpy as np
import pytest
from scipy import signal

import flexarm

from conftest import SPEC

QUANSER = SPEC / "scenarios" / "core" / "quanser_flexible_link.toml"
STEP = {"reference.amplitudes": [], "reference.frequencies": [], "reference.phases": [], "reference.offset": 0.3,
        "sim.t_final": 2.0, "sim.dt": 2.5e-4}


def _sc(**over):
    return flexarm.load_scenario(QUANSER, {**STEP, **over})


@pytest.mark.parametrize("order", [1, 2, 3, 4])
def test_the_run_tracks_scipys_butterworth_step_response(order):
    wc = 8.0
    r = flexarm.simulate(_sc(**{"link.prefilter_order": order, "link.prefilter_cutoff": wc}))
    b, a = signal.butter(order, wc, analog=True)
    _, y = signal.step((b, a), T=r.t)
    np.testing.assert_allclose(r.q_command, 0.3 * y, rtol=0, atol=1e-9)
    w, h = signal.freqs(b, a, worN=[0.0, wc])
    assert abs(h[0]) == pytest.approx(1.0, abs=1e-12) and abs(h[1]) == pytest.approx(1 / math.sqrt(2), abs=1e-12)
    np.testing.assert_array_equal(r.q_ref, np.full_like(r.t, 0.3))


def test_the_applied_torque_is_scipys_notch_of_the_command():
    zz, zp, w = 0.05, 0.4, 26.0
    r = flexarm.simulate(_sc(**{"link.notch": "command", "link.notch_frequency": w, "link.notch_zero_damping": zz,
                                "link.notch_pole_damping": zp}))
    num, den = [1.0, 2 * zz * w, w * w], [1.0, 2 * zp * w, w * w]
    _, y, _ = signal.lsim((num, den), r.motor_torque, r.t)  # the command linear between samples
    scale = np.abs(r.applied_torque).max()
    assert np.abs(r.applied_torque - r.motor_torque).max() > 0.1 * scale
    np.testing.assert_allclose(r.applied_torque, y, rtol=0, atol=1e-5 * scale)
    _, h = signal.freqs(num, den, worN=[0.0, w])
    assert abs(h[0]) == pytest.approx(1.0, abs=1e-14) and abs(h[1]) == pytest.approx(zz / zp, abs=1e-12)


@pytest.mark.parametrize("key,value,extra,rule", [
    ("link.notch_zero_damping", 0.6, {"link.notch": "command"}, "< link.notch_pole_damping"),
    ("link.prefilter_order", 5, {"link.prefilter_cutoff": 4.0}, "0 (none) to 4"),
    ("link.prefilter_cutoff", 0.0, {"link.prefilter_order": 2}, "> 0"),
    ("link.prefilter_cutoff", 2e3, {"link.prefilter_order": 2}, "resolved by sim.dt"),
    ("link.notch_frequency", 2e3, {"link.notch": "command"}, "resolved by sim.dt"),
    ("link.notch", "measured", {}, "none, command"),
    ("link.measurement", "strain", {}, "hub, tip"),
])
def test_bad_filter_options_are_refused_naming_the_key(key, value, extra, rule):
    with pytest.raises(flexarm.ScenarioError, match=key.replace(".", r"\.")) as e:
        flexarm.simulate(_sc(**{**extra, key: value}))
    assert rule in str(e.value) and e.value.key == key
