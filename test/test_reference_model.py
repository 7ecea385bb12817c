"""ReferenceModel: exact ZOH against the analytic second-order response, wrap, limits, errors."""
import math

import numpy as np
import pytest

from reference_generator.model import (DEFAULT_OMEGA_N, DEFAULT_ZETA, ReferenceModel,
                                       settling_time, step_response, wrap_to_pi)

DEG = math.pi / 180.0


def analytic(t, step, omega_n, zeta):
    """Independent closed forms of the step response from rest (psi - psi0, r)."""
    t = np.asarray(t, dtype=float)
    w = omega_n
    if zeta == 1.0:
        psi = step * (1.0 - (1.0 + w * t) * np.exp(-w * t))
        r = step * w * w * t * np.exp(-w * t)
    elif zeta < 1.0:
        wd = w * math.sqrt(1.0 - zeta ** 2)
        phase = math.acos(zeta)
        psi = step * (1.0 - np.exp(-zeta * w * t) / math.sqrt(1.0 - zeta ** 2)
                      * np.sin(wd * t + phase))
        r = step * w / math.sqrt(1.0 - zeta ** 2) * np.exp(-zeta * w * t) * np.sin(wd * t)
    else:
        raise NotImplementedError
    return psi, r


@pytest.mark.parametrize('zeta', [1.0, 0.7, 0.3])
@pytest.mark.parametrize('dt', [0.05, 0.1, 1.0, 2.5, 7.0, 60.0])
def test_step_response_matches_analytic(zeta, dt):
    omega_n = 0.003 if zeta == 1.0 else 0.01
    step = 45.0 * DEG
    model = ReferenceModel(omega_n, zeta)
    model.reset(0.0)
    n = int(round(3000.0 / dt)) if dt >= 1.0 else 4000
    times = dt * np.arange(n + 1)
    psi, r = model.simulate(step, times)
    psi_a, r_a = analytic(times, step, omega_n, zeta)
    assert np.max(np.abs(psi - psi_a)) < 1e-9
    assert np.max(np.abs(r - r_a)) < 1e-9


@pytest.mark.parametrize('zeta', [1.0, 0.5])
def test_single_big_steps_are_exact(zeta):
    omega_n = 0.003
    for t in [0.1, 1.0, 33.3, 250.0, 1000.0, 1944.64, 5000.0]:
        model = ReferenceModel(omega_n, zeta)
        model.reset(0.2, 0.0)
        psi, r = model.step(0.2 + 30.0 * DEG, t)
        psi_a, r_a = analytic(t, 30.0 * DEG, omega_n, zeta)
        assert psi == pytest.approx(0.2 + float(psi_a), abs=1e-9)
        assert r == pytest.approx(float(r_a), abs=1e-9)


def test_from_nonzero_rate_matches_linear_solution():
    omega_n, zeta = 0.004, 0.8
    a = np.array([[0.0, 1.0], [-omega_n ** 2, -2 * zeta * omega_n]])
    model = ReferenceModel(omega_n, zeta)
    model.reset(0.1, 1e-3)
    target = 0.5
    for t in [3.0, 100.0, 800.0]:
        model.reset(0.1, 1e-3)
        psi, r = model.step(target, t)
        # independent: eigen-decomposition of the error dynamics
        vals, vecs = np.linalg.eig(a)
        e = vecs @ np.diag(np.exp(vals * t)) @ np.linalg.inv(vecs) @ np.array([0.1 - target, 1e-3])
        assert psi == pytest.approx(target + e[0].real, abs=1e-12)
        assert r == pytest.approx(e[1].real, abs=1e-12)


def test_discretize_is_zoh_and_cached():
    model = ReferenceModel(0.003, 1.0)
    phi, gamma = model.discretize(2.0)
    # Gamma = (I - Phi) [1, 0]^T for this model (unit static gain)
    assert gamma == pytest.approx(np.array([1.0 - phi[0, 0], -phi[1, 0]]), abs=1e-15)
    # the model's own cache is reused (same object) and copies are handed out
    assert model._zoh(2.0) is model._zoh(2.0)
    phi[0, 0] = 99.0
    assert model.discretize(2.0)[0][0, 0] != 99.0


def test_step_response_helper_agrees():
    t = np.linspace(0, 4000, 101)
    for zeta in (1.0, 0.6):
        got = step_response(t, 0.7, 0.003, zeta)
        ref = analytic(t, 0.7, 0.003, zeta)
        assert np.allclose(got[0], ref[0], atol=1e-12)
        assert np.allclose(got[1], ref[1], atol=1e-15)


def test_defaults_settle_like_the_paper():
    assert DEFAULT_OMEGA_N == 0.003 and DEFAULT_ZETA == 1.0
    ts = settling_time()
    assert ts == pytest.approx(5.83392 / 0.003, rel=1e-5)
    assert 1800.0 < ts < 2100.0
    model = ReferenceModel()
    model.reset(0.0)
    t = np.arange(0.0, 4000.0 + 1.0)
    psi, _ = model.simulate(45.0 * DEG, t)
    outside = np.nonzero(np.abs(psi - 45.0 * DEG) > 0.02 * 45.0 * DEG)[0]
    assert t[outside[-1]] == pytest.approx(ts, abs=1.0)
    assert psi.max() <= 45.0 * DEG + 1e-12  # critically damped: no overshoot


def test_steady_state_reaches_command():
    for zeta in (1.0, 0.4, 2.0):
        model = ReferenceModel(0.003, zeta)
        model.reset(-0.3)
        for _ in range(500):  # 50 000 s: the over-damped slow pole is 0.27 omega_n
            psi, r = model.step(0.9, 100.0)
        assert psi == pytest.approx(0.9, abs=1e-9)
        assert r == pytest.approx(0.0, abs=1e-12)


def test_wrap_across_north_turns_short_way():
    model = ReferenceModel()
    model.reset(170.0 * DEG)
    psi, r = model.step(-170.0 * DEG, 10.0)
    assert r > 0.0  # to starboard, increasing heading
    assert model.target == pytest.approx(190.0 * DEG)
    for _ in range(100):
        psi, r = model.step(-170.0 * DEG, 100.0)
    assert psi == pytest.approx(-170.0 * DEG, abs=1e-9)
    assert model.psi_d_unwrapped == pytest.approx(190.0 * DEG, abs=1e-9)
    # the path never went below 170 deg: it went +20 deg
    headings = []
    model.reset(170.0 * DEG)
    for _ in range(600):
        model.step(-170.0 * DEG, 5.0)
        headings.append(model.psi_d_unwrapped)
    assert min(headings) >= 170.0 * DEG and max(headings) <= 190.0 * DEG + 1e-12


def test_wrap_the_other_way_and_returned_heading_wrapped():
    model = ReferenceModel()
    model.reset(-175.0 * DEG)
    psi, r = model.step(175.0 * DEG, 50.0)
    assert r < 0.0  # to port: -175 -> -185 (= 175)
    for _ in range(100):
        psi, _ = model.step(175.0 * DEG, 100.0)
        assert -math.pi <= psi < math.pi
    assert psi == pytest.approx(175.0 * DEG, abs=1e-9)
    # a command given as an equivalent angle gives the same response
    a, b = ReferenceModel(), ReferenceModel()
    a.reset(0.0)
    b.reset(0.0)
    assert a.step(10 * DEG, 300.0) == pytest.approx(b.step(10 * DEG + 4 * math.pi, 300.0),
                                                   abs=1e-12)


def test_wrap_to_pi():
    assert wrap_to_pi(math.pi) == -math.pi
    assert wrap_to_pi(-math.pi) == -math.pi
    assert wrap_to_pi(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    assert wrap_to_pi(0.3) == 0.3 and wrap_to_pi(-1e-300) == -1e-300
    assert wrap_to_pi(0.3 + 2 * math.pi) == pytest.approx(0.3, abs=1e-15)


def test_rate_limit_respected_and_reached():
    max_rate = 0.03 * DEG  # the unlimited peak for 45 deg is 0.05 deg/s
    model = ReferenceModel(max_rate=max_rate)
    model.reset(0.0)
    dt = 1.0
    psi, r = model.simulate(45.0 * DEG, np.arange(0.0, 6000.0 + dt, dt))
    assert np.max(np.abs(r)) <= max_rate
    assert np.max(np.abs(r)) == pytest.approx(max_rate)
    assert psi.max() <= 45.0 * DEG + 1e-9  # no overshoot with a rate limit
    assert psi[-1] == pytest.approx(45.0 * DEG, abs=1e-4)


@pytest.mark.parametrize('dt', [0.5, 1.0, 10.0])
def test_accel_limit_respected(dt):
    max_accel = 3e-6  # the unlimited peak for 45 deg is 7.1e-6 rad/s^2
    model = ReferenceModel(max_accel=max_accel, max_rate=0.04 * DEG)
    model.reset(0.0)
    psi, r = model.simulate(45.0 * DEG, np.arange(0.0, 8000.0 + dt, dt))
    assert np.max(np.abs(np.diff(r))) <= max_accel * dt * (1 + 1e-9)
    assert np.max(np.abs(r)) <= 0.04 * DEG
    assert psi[-1] == pytest.approx(45.0 * DEG, abs=0.2 * DEG)


def test_limits_that_never_bind_give_the_exact_result():
    exact = ReferenceModel()
    loose = ReferenceModel(max_rate=1.0, max_accel=1.0)
    exact.reset(0.0)
    loose.reset(0.0)
    t = np.arange(0.0, 3000.0, 7.0)
    a = exact.simulate(0.5, t)
    b = loose.simulate(0.5, t)
    assert np.max(np.abs(a[0] - b[0])) < 1e-12
    assert np.max(np.abs(a[1] - b[1])) < 1e-12


def test_zero_or_none_means_no_limit():
    for value in (None, 0.0, math.inf):
        model = ReferenceModel(max_rate=value, max_accel=value)
        assert model.max_rate is None and model.max_accel is None and not model.limited


def test_state_properties_are_read_only():
    model = ReferenceModel()
    model.reset(0.3, 1e-4)
    assert model.state == (0.3, 1e-4)
    for name in ('psi_d', 'r_d', 'state', 'omega_n', 'zeta', 'max_rate', 'max_accel'):
        with pytest.raises(AttributeError):
            setattr(model, name, 1.0)


@pytest.mark.parametrize('kwargs, word', [
    ({'omega_n': 0.0}, 'omega_n'), ({'omega_n': -1.0}, 'omega_n'),
    ({'omega_n': math.nan}, 'omega_n'), ({'omega_n': math.inf}, 'omega_n'),
    ({'omega_n': 'fast'}, 'omega_n'),
    ({'zeta': 0.0}, 'zeta'), ({'zeta': -0.5}, 'zeta'), ({'zeta': math.nan}, 'zeta'),
    ({'max_rate': -1e-3}, 'max_rate'), ({'max_rate': math.nan}, 'max_rate'),
    ({'max_accel': -1e-6}, 'max_accel'), ({'max_substep': 0.0}, 'max_substep'),
])
def test_bad_parameters_raise(kwargs, word):
    with pytest.raises(ValueError, match=word):
        ReferenceModel(**kwargs)


def test_bad_step_inputs_raise_and_leave_state():
    model = ReferenceModel()
    model.reset(0.1)
    model.step(0.5, 10.0)
    before = (model.psi_d_unwrapped, model.r_d)
    for command, dt, word in [(math.nan, 1.0, 'psi_command'), (math.inf, 1.0, 'psi_command'),
                              (0.5, 0.0, 'dt'), (0.5, -1.0, 'dt'), (0.5, math.nan, 'dt'),
                              (0.5, math.inf, 'dt'), (None, 1.0, 'psi_command')]:
        with pytest.raises(ValueError, match=word):
            model.step(command, dt)
        assert (model.psi_d_unwrapped, model.r_d) == before
    with pytest.raises(ValueError, match='psi'):
        model.reset(math.nan)
    with pytest.raises(ValueError, match='r'):
        model.reset(0.0, math.inf)
    with pytest.raises(ValueError, match='range'):
        ReferenceModel(omega_n=-1.0)
