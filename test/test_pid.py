"""PID heading autopilot core: control law, sign, saturation, anti-windup, file, closed loop."""
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from fuzzy_autopilot.pid import PIDHeadingController, load_pid

ROOT = Path(__file__).resolve().parents[1]
PID_YAML = ROOT / 'config' / 'controllers' / 'pid.yaml'
LIMIT = math.radians(35)


def test_control_law_and_sign():
    pid = PIDHeadingController(kp=2.0, ki=0.1, kd=50.0, limit=LIMIT, output_sign=-1)
    u, sat = pid.command(0.01, 0.0002, 1.0)
    assert u == pytest.approx(-(2.0 * 0.01 + 50.0 * 0.0002), abs=1e-15) and not sat
    assert pid.integral == pytest.approx(0.01)             # integrated after the command
    u, _ = pid.command(0.01, 0.0, 2.0)
    assert u == pytest.approx(-(2.0 * 0.01 + 0.1 * 0.01), abs=1e-15)
    assert pid.integral == pytest.approx(0.03)
    plus = PIDHeadingController(2.0, 0.0, 0.0, LIMIT, output_sign=1)
    assert plus.command(0.01, 0.0, 1.0)[0] == pytest.approx(0.02)


def test_saturation_is_reported_not_silent():
    pid = PIDHeadingController(kp=10.0, ki=0.0, kd=0.0, limit=LIMIT)
    u, sat = pid.command(0.2, 0.0, 1.0)
    assert sat and u == -LIMIT and pid.last_unsaturated == pytest.approx(-2.0)
    u, sat = pid.command(-0.2, 0.0, 1.0)
    assert sat and u == LIMIT
    assert pid.saturation_count == 2
    u, sat = pid.command(0.01, 0.0, 1.0)
    assert not sat and pid.saturation_count == 2


def test_conditional_integration_anti_windup():
    pid = PIDHeadingController(kp=10.0, ki=0.05, kd=0.0, limit=LIMIT)
    for _ in range(100):                                    # saturated, same direction
        _, sat = pid.command(0.3, 0.0, 1.0)
        assert sat
    assert pid.integral == 0.0
    _, sat = pid.command(-0.3, 0.0, 1.0)                    # saturated the other way: frozen
    assert sat and pid.integral == 0.0
    _, sat = pid.command(-0.01, 0.0, 1.0)                   # not saturated: integrates
    assert not sat and pid.integral == pytest.approx(-0.01)
    unwind = PIDHeadingController(kp=1.0, ki=0.1, kd=0.0, limit=0.05)
    unwind.integral = 1.0                                   # ki * I = 0.1 rad > limit
    _, sat = unwind.command(-0.01, 0.0, 1.0)                # saturated, but e opposes v
    assert sat and unwind.integral == pytest.approx(0.99)
    windup = PIDHeadingController(kp=10.0, ki=0.05, kd=0.0, limit=LIMIT, anti_windup='none')
    for _ in range(100):
        windup.command(0.3, 0.0, 1.0)
    assert windup.integral == pytest.approx(30.0)


def test_integral_limit_and_reset():
    pid = PIDHeadingController(kp=0.0, ki=0.1, kd=0.0, limit=LIMIT, integral_limit=0.05)
    for _ in range(100):
        pid.command(0.01, 0.0, 1.0)
    assert pid.ki * pid.integral == pytest.approx(0.05)
    pid.reset()
    assert pid.integral == 0.0 and pid.saturation_count == 0


@pytest.mark.parametrize('args,match', [
    ((math.nan, 0.0, 1.0), 'heading_error'),
    ((0.0, math.inf, 1.0), 'heading_rate_error'),
    ((0.0, 0.0, 0.0), 'dt must be > 0'),
    ((0.0, 0.0, None), 'dt'),
])
def test_bad_inputs(args, match):
    with pytest.raises(ValueError, match=match):
        PIDHeadingController(1.0, 0.0, 0.0, LIMIT).command(*args)


@pytest.mark.parametrize('kwargs,match', [
    (dict(kp=-1.0), 'kp must be >= 0'),
    (dict(limit=0.0), 'limit must be > 0'),
    (dict(output_sign=0), 'output_sign'),
    (dict(anti_windup='clamp'), 'anti_windup'),
    (dict(kd=math.nan), 'kd'),
])
def test_constructor_validation(kwargs, match):
    args = dict(kp=1.0, ki=0.0, kd=0.0, limit=LIMIT)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        PIDHeadingController(**args)


def test_shipped_gains():
    pid = load_pid()
    doc = yaml.safe_load(PID_YAML.read_text())
    assert (pid.kp, pid.ki, pid.kd) == (doc['gains']['kp'], doc['gains']['ki'],
                                        doc['gains']['kd'])
    assert pid.limit == pytest.approx(LIMIT) and pid.output_sign == -1.0
    assert pid.anti_windup == 'conditional'
    # the gains are the documented pole placement on the deep-water Nomoto model
    K, T, wn, zeta = (doc['design'][k] for k in ('K', 'T', 'wn', 'zeta'))
    assert pid.kp == pytest.approx(T * wn ** 2 / K, rel=0.01)
    assert pid.kd == pytest.approx((2 * zeta * wn * T - 1) / K, rel=0.01)
    assert pid.ki == pytest.approx(wn * pid.kp / 10, rel=0.01)


def test_file_errors(tmp_path):
    doc = yaml.safe_load(PID_YAML.read_text())
    del doc['gains']['kd']
    path = tmp_path / 'pid.yaml'
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(ValueError, match="gains: missing key 'kd'"):
        load_pid(path)
    doc = yaml.safe_load(PID_YAML.read_text())
    doc['gain'] = doc.pop('gains')
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(ValueError, match='unknown key'):
        load_pid(path)
    with pytest.raises(ValueError, match='cannot read'):
        load_pid(tmp_path / 'missing.yaml')


@pytest.mark.parametrize('depth,max_error_deg', [(24.0, 1.0), (200.0, 0.5)])
def test_course_change_45_deg(depth, max_error_deg):
    """45 deg change on the critically damped reference (wn = 0.003 rad/s): tracks it."""
    from tanker_sim.model import TankerParams, step
    params = TankerParams()
    pid = load_pid()
    x = np.array([8.23, 0, 0, 0, 0, 0, 0, 80.0])
    wn, psi_c = 0.003, math.radians(45)
    psi_d = r_d = 0.0
    errors, rudders = [], []
    for k in range(2500):
        e = (psi_d - x[5] + math.pi) % (2 * math.pi) - math.pi
        delta, saturated = pid.command(e, r_d - x[2], 1.0)
        assert not saturated
        errors.append(e)
        rudders.append(delta)
        x = step(x, [delta, 80.0, depth], 1.0, params, 'rk4')
        t = k + 1.0
        psi_d = psi_c * (1 - (1 + wn * t) * math.exp(-wn * t))
        r_d = psi_c * wn * wn * t * math.exp(-wn * t)
    errors = np.degrees(errors)
    assert np.abs(errors).max() < max_error_deg
    assert abs(errors[-1]) < 0.02
    assert np.degrees(np.abs(rudders)).max() < 5.0
    assert math.degrees(x[5]) > 44.7             # psi_d(2500 s) = 44.79 deg
