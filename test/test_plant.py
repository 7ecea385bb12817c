"""The Plant core: integration over control periods, depth profiles, exact time, bad input."""
import math

import numpy as np
import pytest

from tanker_sim import model
from tanker_sim.model import TankerParams
from tanker_sim.plant import DepthProfile, Plant, profile_from_pairs

X0 = [8.23, 0, 0, 0, 0, 0, 0, 80.0]


def test_advance_equals_model_steps():
    plant = Plant(TankerParams(), X0, 24.0, 0.1, 'rk4')
    x = np.array(X0)
    for _ in range(30):
        x = model.step(x, [0.1, 80.0, 24.0], 0.1)
    plant.advance(0.1, 1.0)
    plant.advance(0.1, 2.0)
    np.testing.assert_array_equal(plant.state, x)
    assert plant.time_ns == 3_000_000_000


def test_time_is_exact_over_many_steps():
    plant = Plant(integration_step=0.1)
    for _ in range(1000):
        plant.advance(0.0, 0.3)
    assert plant.time_ns == 300_000_000_000
    assert plant.time == 300.0


def test_outputs_are_wrapped_and_consistent():
    plant = Plant(initial_state=[8.0, 0.1, 0.001, 5.0, 6.0, 7.0, 0.01, 70.0], depth=50.0)
    out = plant.outputs()
    assert out.heading == pytest.approx(7.0 - 2 * math.pi)
    assert out.speed == pytest.approx(math.hypot(8.0, 0.1))
    assert (out.north, out.east, out.depth, out.shaft_speed) == (5.0, 6.0, 50.0, 70.0)


def test_depth_profile_interpolates_and_holds():
    profile = DepthProfile([0.0, 100.0, 300.0], [24.0, 200.0, 100.0])
    assert profile(-1.0) == 24.0 and profile(0.0) == 24.0
    assert profile(50.0) == pytest.approx(112.0)
    assert profile(200.0) == pytest.approx(150.0)
    assert profile(1e6) == 100.0
    assert profile_from_pairs([], 42.0)(5.0) == 42.0
    assert profile_from_pairs([0.0, 30.0, 10.0, 40.0], 0.0)(5.0) == pytest.approx(35.0)


def test_depth_profile_is_used_per_integration_step():
    profile = DepthProfile([0.0, 10.0], [24.0, 200.0])
    plant = Plant(depth=profile, integration_step=1.0, method='euler')
    plant.advance(0.2, 10.0)
    x = np.array(X0)
    for k in range(10):
        x = model.step(x, [0.2, 80.0, profile(float(k))], 1.0, method='euler')
    np.testing.assert_array_equal(plant.state, x)


@pytest.mark.parametrize('times,depths,match', [
    ([0.0, 0.0], [30.0, 40.0], 'increase'), ([0.0, 10.0], [30.0, 10.0], 'draft'),
    ([-1.0], [30.0], '>= 0'), ([], [], 'at least one'), ([0.0], [float('nan')], 'depth'),
])
def test_bad_profiles_are_refused(times, depths, match):
    with pytest.raises(ValueError, match=match):
        DepthProfile(times, depths)


def test_odd_pairs_refused():
    with pytest.raises(ValueError, match='pairs'):
        profile_from_pairs([0.0, 30.0, 5.0], 30.0)


def test_bad_commands_leave_plant_unchanged():
    plant = Plant()
    before = plant.state
    for bad in (float('nan'), float('inf'), 'x', None, True):
        with pytest.raises(ValueError, match='rudder command'):
            plant.advance(bad, 1.0)
    with pytest.raises(ValueError, match='whole number'):
        plant.advance(0.0, 0.15)
    with pytest.raises(ValueError, match='depth'):
        plant.set_depth(18.46)
    for n_c in (0.0, -5.0, 81.0, float('nan')):
        with pytest.raises(ValueError, match='shaft speed'):
            plant.set_shaft_speed_command(n_c)
    np.testing.assert_array_equal(plant.state, before)
    assert plant.time == 0.0 and plant.depth() == 200.0


def test_domain_error_keeps_state():
    """A ship slowed below zero surge by an absurd setting never gets a non-finite state."""
    plant = Plant(initial_state=[0.05, 1.0, -0.05, 0, 0, 0, 0, 1.0], shaft_speed_command=1.0,
                  integration_step=10.0, method='euler')
    before = plant.state
    with pytest.raises(ValueError, match='model domain|u'):
        plant.advance(0.6, 10.0)
    np.testing.assert_array_equal(plant.state, before)
    assert plant.time == 0.0
