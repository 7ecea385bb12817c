"""Physical properties of the tanker model: symmetry, shallow-water switch, limits, bad input."""
import dataclasses
import math

import numpy as np
import pytest

from tanker_sim import model
from tanker_sim.model import TankerParams

X0 = [8.23, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 80.0]
MIRROR = np.array([1, -1, -1, 1, -1, -1, -1, 1], dtype=float)   # mirror about the ship's x axis


# The single-screw propeller terms YT (sway force) and NT (yaw moment) are the model's only
# port/starboard asymmetry: without them a mirrored rudder gives exactly mirrored motion.
SYMMETRIC = dataclasses.replace(TankerParams(), YT=0.0, NT=0.0)


@pytest.mark.parametrize('depth', [24.0, 200.0])
@pytest.mark.parametrize('method', ['euler', 'rk4'])
def test_mirrored_rudder_gives_mirrored_motion(depth, method):
    right = model.simulate(X0, [math.radians(20), 80, depth], 0.5, 1200, SYMMETRIC, method)
    left = model.simulate(X0, [math.radians(-20), 80, depth], 0.5, 1200, SYMMETRIC, method)
    np.testing.assert_allclose(left, right * MIRROR, rtol=0, atol=1e-9)


def test_propeller_terms_are_the_only_asymmetry():
    x = np.array([7.5, 0.2, 0.002, 0, 0, 0.3, 0.1, 75.0])
    ui, ui_m = [0.15, 80, 30.0], [-0.15, 80, 30.0]
    mirrored = model.derivatives(x * MIRROR, ui_m)
    plain = model.derivatives(x, ui) * MIRROR
    p = TankerParams()
    n = x[7] / 60
    gT = 1 / p.L * p.Tuu * x[0] ** 2 + p.Tun * x[0] * n + p.L * p.Tnn * abs(n) * n
    z = model.depth_ratio(30.0)
    # the difference is twice the propeller side force / moment
    assert (mirrored - plain)[1] == pytest.approx(2 * p.YT * gT / (p.m22 - p.Yvdotz * z))
    assert (mirrored - plain)[2] == pytest.approx(
        2 * p.NT * gT / (p.L * (p.m33 - p.Nrdotz * z)))
    np.testing.assert_allclose(np.delete(mirrored - plain, [1, 2]), 0.0, atol=1e-15)


def test_positive_rudder_gives_negative_yaw_rate():
    traj = model.simulate(X0, [math.radians(10), 80, 200.0], 1.0, 100)
    assert traj[-1, 2] < 0.0 and traj[-1, 5] < 0.0


def test_shallow_water_switch_at_depth_ratio_0_8():
    p = TankerParams()
    h_switch = p.T + p.T / 0.8
    assert p.shallow_water_depth == pytest.approx(h_switch)
    assert model.depth_ratio(h_switch) == pytest.approx(0.8)
    assert model.shallow_water_yuvz(0.79999) == 0.0
    assert model.shallow_water_yuvz(0.8) == 0.0          # continuous at the switch
    assert model.shallow_water_yuvz(1.6) == pytest.approx(-0.85 * 0.5)
    # sway force responds to Y_uvz only below the switch depth: compare with Y_uvz forced to 0
    x = [8.0, 0.3, 0.001, 0, 0, 0, 0.05, 70.0]
    deep = model.derivatives(x, [0.05, 70, h_switch + 1e-6])
    shallow = model.derivatives(x, [0.05, 70, 24.0])
    no_switch = model.derivatives(x, [0.05, 70, 24.0], dataclasses.replace(p, z_switch=1e9))
    z = model.depth_ratio(24.0)
    yuvz = -0.85 * (1 - 0.8 / z)
    m22 = p.m22 - p.Yvdotz * z
    expected = 1 / p.L * yuvz * x[0] * x[1] * z / m22
    assert shallow[1] - no_switch[1] == pytest.approx(expected, rel=1e-12)
    assert np.all(np.isfinite(deep))


def test_rudder_angle_saturates_at_limit():
    p = TankerParams(rudder_limit=math.radians(35))
    traj = model.simulate(X0, [math.radians(90), 80, 200.0], 1.0, 60, p)
    assert np.max(traj[:, 6]) == pytest.approx(math.radians(35), abs=1e-12)
    assert np.max(traj[:, 6]) <= p.rudder_limit + 1e-15


def test_rudder_rate_limited():
    p = TankerParams()
    traj = model.simulate(X0, [math.radians(30), 80, 200.0], 0.1, 200, p, 'euler')
    rates = np.diff(traj[:, 6]) / 0.1
    assert np.max(np.abs(rates)) <= p.rudder_rate_limit * (1 + 1e-12)
    assert rates[0] == pytest.approx(p.rudder_rate_limit)


def test_shaft_limit_and_lag():
    p = TankerParams()
    traj = model.simulate([8.23, 0, 0, 0, 0, 0, 0, 0], [0.0, 200.0, 200.0], 1.0, 1000, p)
    assert np.max(traj[:, 7]) <= 80.0 + 1e-9
    assert traj[50, 7] == pytest.approx(80 * (1 - math.exp(-1)), rel=1e-3)   # Tm = 50 s


def test_straight_course_without_rudder_stays_straight_only_without_propeller_asymmetry():
    traj = model.simulate(X0, [0.0, 80, 24.0], 1.0, 300, SYMMETRIC)
    assert np.max(np.abs(traj[:, [1, 2, 4, 5]])) == 0.0
    drifting = model.simulate(X0, [0.0, 80, 200.0], 1.0, 300)
    assert abs(drifting[-1, 5]) > 1e-3     # the real ship needs a rudder offset to hold course


@pytest.mark.parametrize('h', [18.46, 10.0, -5.0])
def test_depth_at_or_below_draft_is_rejected(h):
    with pytest.raises(ValueError, match='water depth h.*draft'):
        model.derivatives(X0, [0.0, 80, h])
    with pytest.raises(ValueError, match='water depth h'):
        model.depth_ratio(h)


@pytest.mark.parametrize('bad', [float('nan'), float('inf'), -float('inf'), 'ten', None])
@pytest.mark.parametrize('index,name', [(0, 'rudder command'), (1, 'shaft speed'),
                                        (2, 'water depth')])
def test_non_finite_input_is_rejected(bad, index, name):
    ui = [0.1, 80.0, 100.0]
    ui[index] = bad
    with pytest.raises(ValueError, match=name):
        model.step(X0, ui, 1.0)


@pytest.mark.parametrize('index', range(8))
def test_non_finite_state_is_rejected(index):
    x = list(X0)
    x[index] = float('nan')
    with pytest.raises(ValueError, match=model.STATE_NAMES[index]):
        model.derivatives(x, [0, 80, 100])


@pytest.mark.parametrize('u', [0.0, -1.0])
def test_non_positive_surge_is_rejected(u):
    x = list(X0)
    x[0] = u
    with pytest.raises(ValueError, match='u .*> 0'):
        model.step(x, [0, 80, 100], 1.0)


def test_negative_shaft_command_and_bad_steps_rejected():
    with pytest.raises(ValueError, match='n_c must be >= 0'):
        model.step(X0, [0, -10, 100], 1.0)
    for dt in (0.0, -1.0, float('nan')):
        with pytest.raises(ValueError, match='dt'):
            model.step(X0, [0, 80, 100], dt)
    with pytest.raises(ValueError, match='method'):
        model.step(X0, [0, 80, 100], 1.0, method='rk45')
    with pytest.raises(ValueError, match='shape'):
        model.derivatives(X0[:7], [0, 80, 100])


def test_params_are_frozen_and_validated():
    p = TankerParams()
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.T = 1.0
    with pytest.raises(ValueError, match='rudder_limit'):
        TankerParams(rudder_limit=-0.1)
    with pytest.raises(ValueError, match='shaft_time_constant'):
        TankerParams(shaft_time_constant=float('nan'))


def test_step_does_not_modify_its_input():
    x = np.array(X0)
    before = x.copy()
    model.step(x, [0.2, 80, 50], 1.0)
    np.testing.assert_array_equal(x, before)
