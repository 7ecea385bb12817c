"""The tanker model reproduces GNU Octave runs of MSS tanker.m (test/data/reference)."""
import math
import os

import numpy as np
import pytest

from tanker_sim import model

DATA = os.path.join(os.path.dirname(__file__), 'data', 'reference')
CASES = [('octave_tanker_h200.csv.gz', 200.0, 'euler'),
         ('octave_tanker_h24.csv.gz', 24.0, 'euler'),
         ('octave_tanker_h200_rk4.csv.gz', 200.0, 'rk4'),
         ('octave_tanker_h24_rk4.csv.gz', 24.0, 'rk4')]
# reference columns: t, u, v, r, psi, delta, n, x, y, U ; our state: u v r x y psi delta n
REF_TO_STATE = {'u': 1, 'v': 2, 'r': 3, 'psi': 4, 'delta': 5, 'n': 6, 'x': 7, 'y': 8}


@pytest.mark.parametrize('filename,depth,method', CASES)
def test_matches_octave_every_state_every_row(filename, depth, method):
    ref = np.loadtxt(os.path.join(DATA, filename), delimiter=',', skiprows=1)
    assert ref.shape == (2001, 10)
    x0 = [8.23, 0, 0, 0, 0, 0, 0, 0]
    traj = model.simulate(x0, [math.radians(10.0), 80.0, depth], 1.0, 2000,
                          model.TankerParams.tanker_m(), method)
    for name, col in REF_TO_STATE.items():
        i = model.STATE_NAMES.index(name)
        err = np.max(np.abs(traj[:, i] - ref[:, col]))
        assert err <= 1e-9, f'{name}: max abs error {err:.3e} against Octave ({filename})'
    speeds = np.hypot(traj[:, 0], traj[:, 1])
    assert np.max(np.abs(speeds - ref[:, 9])) <= 1e-9


def test_check_figures_of_reference_readme():
    p = model.TankerParams.tanker_m()
    x1 = model.step([8.23, 0, 0, 0, 0, 0, 0, 0], [math.radians(10), 80, 200], 1.0, p, 'euler')
    assert x1[0] == pytest.approx(8.2207872547217455, abs=1e-15)
    assert x1[6] == pytest.approx(0.0406662, abs=1e-7)
    assert x1[7] == pytest.approx(1.6, abs=1e-12)


def test_tanker_m_limits_are_those_of_tanker_m():
    p = model.TankerParams.tanker_m()
    assert p.rudder_limit == pytest.approx(math.radians(10.0))
    assert p.rudder_rate_limit == pytest.approx(math.radians(2.33))
    assert p.shaft_limit == 80.0
    default = model.TankerParams()
    assert default.rudder_limit == pytest.approx(math.radians(35.0))
    assert default.rudder_rate_limit == pytest.approx(math.radians(2.33))
