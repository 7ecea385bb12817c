"""The simulated ship: tanker model, water depth over time and a fixed-step integrator.

ROS-free. The plant node and the offline simulator both drive a :class:`Plant`, so a run over
ROS and a run without it make the same floating-point operations in the same order.
"""
from __future__ import annotations

import bisect
import math
from typing import Optional, Sequence

import numpy as np

from tanker_sim import frames, model
from tanker_sim.model import TankerParams

__all__ = ['DepthProfile', 'Plant', 'PlantOutputs', 'MAX_DEPTH', 'profile_from_pairs']

#: Deepest water accepted (m): deeper than any ocean, so a typo such as 2e5 is caught.
MAX_DEPTH = 11000.0


def _check_depth(h, params: TankerParams, what: str = 'depth') -> float:
    if isinstance(h, bool) or not isinstance(h, (int, float, np.floating, np.integer)):
        raise ValueError(f'{what} must be a number of metres, got {h!r}')
    h = float(h)
    if not math.isfinite(h) or h <= params.T or h > MAX_DEPTH:
        raise ValueError(f'{what} must be in ({params.T}, {MAX_DEPTH}] m (deeper than the '
                         f'draft T = {params.T} m), got {h!r}')
    return h


class DepthProfile:
    """Water depth as a piecewise-linear function of time, held constant outside its knots.

    Parameters
    ----------
    times : sequence of float
        Knot times (s), strictly increasing, >= 0.
    depths : sequence of float
        Depth (m) at each knot, each > draft T and <= :data:`MAX_DEPTH`.
    params : TankerParams
        Gives the draft T.
    """

    def __init__(self, times: Sequence[float], depths: Sequence[float],
                 params: TankerParams = TankerParams()):
        times = [float(t) for t in times]
        if len(times) == 0 or len(times) != len(depths):
            raise ValueError('depth profile needs as many times as depths, at least one, got '
                             f'{len(times)} times and {len(depths)} depths')
        for i, t in enumerate(times):
            if not math.isfinite(t) or t < 0.0:
                raise ValueError(f'depth profile time[{i}] must be finite and >= 0 s, got {t!r}')
            if i and t <= times[i - 1]:
                raise ValueError(f'depth profile times must increase strictly, got {times[i - 1]}'
                                 f' then {t} s')
        self.times = tuple(times)
        self.depths = tuple(_check_depth(h, params, f'depth profile depth[{i}]')
                            for i, h in enumerate(depths))

    @classmethod
    def constant(cls, depth: float, params: TankerParams = TankerParams()) -> 'DepthProfile':
        """A profile that is ``depth`` (m) at every time."""
        return cls([0.0], [depth], params)

    @property
    def is_constant(self) -> bool:
        return len(self.times) == 1

    def __call__(self, t: float) -> float:
        """Depth (m) at time ``t`` (s): linear between knots, held outside them."""
        times, depths = self.times, self.depths
        if t <= times[0]:
            return depths[0]
        if t >= times[-1]:
            return depths[-1]
        i = bisect.bisect_right(times, t)
        t0, t1, h0, h1 = times[i - 1], times[i], depths[i - 1], depths[i]
        return h0 + (h1 - h0) * (t - t0) / (t1 - t0)

    def __repr__(self):
        return f'DepthProfile(times={list(self.times)}, depths={list(self.depths)})'


class PlantOutputs:
    """What the plant publishes at one instant, in SI units and the project's conventions.

    Attributes: ``time`` (s), ``heading`` (rad, compass, wrapped to [-pi, pi)), ``yaw_rate``
    (rad/s, + to starboard), ``rudder_angle`` (rad, model sign), ``speed`` (m/s), ``depth`` (m),
    ``north``, ``east`` (m, NED), ``u``, ``v`` (m/s, body FRD), ``shaft_speed`` (rpm).
    """

    __slots__ = ('time', 'heading', 'yaw_rate', 'rudder_angle', 'speed', 'depth', 'north',
                 'east', 'u', 'v', 'shaft_speed')

    def __init__(self, time: float, state: Sequence[float], depth: float):
        self.time = time
        self.u, self.v, self.yaw_rate = state[0], state[1], state[2]
        self.north, self.east = state[3], state[4]
        self.heading = frames.wrap_to_pi(state[5])
        self.rudder_angle = state[6]
        self.shaft_speed = state[7]
        self.speed = math.sqrt(state[0] * state[0] + state[1] * state[1])
        self.depth = depth

    def as_dict(self) -> dict:
        return {name: getattr(self, name) for name in self.__slots__}


class Plant:
    """The tanker integrated with fixed steps, the input held over each control interval.

    Parameters
    ----------
    params : TankerParams
        Model coefficients and actuator limits.
    initial_state : sequence of float, shape (8,)
        ``[u, v, r, x, y, psi, delta, n]`` (m/s, m/s, rad/s, m, m, rad, rad, rpm).
    depth : float or DepthProfile
        Water depth (m), constant or over time. With a profile, the depth is evaluated at the
        start of every integration step and held over it.
    integration_step : float
        Fixed step (s) of the integrator, > 0.
    method : {'rk4', 'euler'}
        Integration method (see :func:`tanker_sim.model.step`).
    shaft_speed_command : float
        Commanded shaft speed n_c (rpm), in (0, shaft_limit].
    """

    def __init__(self, params: TankerParams = TankerParams(),
                 initial_state: Optional[Sequence[float]] = None,
                 depth=200.0, integration_step: float = 0.1, method: str = 'rk4',
                 shaft_speed_command: float = 80.0):
        self.params = params
        x0 = model.initial_state() if initial_state is None else initial_state
        self._x = model.validate_state(np.array(x0, dtype=float), params).tolist()
        self._t_ns = 0          # simulation time, integer nanoseconds: exact and deterministic
        self.set_integration(integration_step, method)
        self.set_depth(depth)
        self.set_shaft_speed_command(shaft_speed_command)

    # -- configuration -------------------------------------------------------------------------
    def set_integration(self, integration_step: float, method: str) -> None:
        """Set the integration step (s, > 0) and method ('rk4' or 'euler')."""
        if isinstance(integration_step, bool) or not isinstance(integration_step, (int, float)) \
                or not math.isfinite(integration_step) or integration_step <= 0.0:
            raise ValueError(f'integration_step must be a finite number > 0 s, '
                             f'got {integration_step!r}')
        if method not in ('rk4', 'euler'):
            raise ValueError(f"integration_method must be 'rk4' or 'euler', got {method!r}")
        step_ns = round(integration_step * 1e9)
        if step_ns < 1:
            raise ValueError(f'integration_step must be at least 1 ns, got {integration_step!r}')
        self._step_ns = step_ns
        self.integration_step = step_ns * 1e-9
        self.method = method

    def set_depth(self, depth) -> None:
        """Set a constant depth (m) or a :class:`DepthProfile`."""
        if isinstance(depth, DepthProfile):
            self.depth_profile = depth
        else:
            self.depth_profile = DepthProfile.constant(_check_depth(depth, self.params),
                                                       self.params)

    def set_shaft_speed_command(self, n_c: float) -> None:
        """Set the commanded shaft speed n_c (rpm), in (0, shaft_limit]."""
        if isinstance(n_c, bool) or not isinstance(n_c, (int, float)) or not math.isfinite(n_c) \
                or n_c <= 0.0 or n_c > self.params.shaft_limit:
            raise ValueError(f'shaft speed command must be in (0, {self.params.shaft_limit}] '
                             f'rpm, got {n_c!r}')
        self.shaft_speed_command = float(n_c)

    # -- state -----------------------------------------------------------------------------------
    @property
    def time(self) -> float:
        """Simulation time (s)."""
        return self._t_ns * 1e-9

    @property
    def time_ns(self) -> int:
        """Simulation time (integer ns), exact."""
        return self._t_ns

    @property
    def state(self) -> np.ndarray:
        """A copy of the state ``[u, v, r, x, y, psi, delta, n]``."""
        return np.array(self._x)

    def depth(self, t: Optional[float] = None) -> float:
        """Water depth (m) at time ``t`` (default: now)."""
        return self.depth_profile(self.time if t is None else t)

    def outputs(self) -> PlantOutputs:
        """The published quantities at the current time."""
        return PlantOutputs(self.time, self._x, self.depth())

    def advance(self, rudder_command: float, duration: float) -> PlantOutputs:
        """Integrate over ``duration`` (s) with the rudder command (rad) held.

        ``duration`` must be a whole number of integration steps (to 1e-9 relative). The state
        is only replaced when the whole interval succeeded: on a ValueError (bad command,
        or a state leaving the model's domain) the plant is unchanged.
        """
        if isinstance(rudder_command, bool) or not isinstance(rudder_command, (int, float)) \
                or not math.isfinite(rudder_command):
            raise ValueError(f'rudder command must be a finite angle in rad, '
                             f'got {rudder_command!r}')
        substeps = self.substeps(duration)
        h, h_ns, t0_ns = self.integration_step, self._step_ns, self._t_ns
        x = self._x
        p, method, n_c = self.params, self.method, self.shaft_speed_command
        for i in range(substeps):
            depth = self.depth_profile((t0_ns + i * h_ns) * 1e-9)
            x = model._step_list(x, rudder_command, n_c, depth, h, p, method)
        if not all(math.isfinite(value) for value in x) or x[0] <= 0.0:
            raise ValueError(f'integration left the model domain after t = {t0_ns * 1e-9} s '
                             f'(state {x}); plant state kept at t = {t0_ns * 1e-9} s')
        self._x = x
        self._t_ns = t0_ns + substeps * h_ns
        return self.outputs()

    def substeps(self, duration: float) -> int:
        """Number of integration steps in ``duration`` (s); ValueError if not whole."""
        if isinstance(duration, bool) or not isinstance(duration, (int, float)) \
                or not math.isfinite(duration) or duration <= 0.0:
            raise ValueError(f'duration must be a finite number > 0 s, got {duration!r}')
        n = round(duration * 1e9 / self._step_ns)
        if n < 1 or abs(n * self._step_ns - duration * 1e9) > 1e-3 * max(1.0, duration):
            raise ValueError(f'control period {duration} s must be a whole number of '
                             f'integration steps of {self.integration_step} s')
        return n


def profile_from_pairs(pairs: Sequence[float], depth: float,
                       params: TankerParams = TankerParams()) -> DepthProfile:
    """A DepthProfile from flat pairs ``[t0, h0, t1, h1, ...]`` (s, m), or the constant
    ``depth`` (m) when ``pairs`` is empty."""
    pairs = list(pairs)
    if not pairs:   # checked here so that an error names 'depth', not 'depth profile depth[0]'
        return DepthProfile.constant(_check_depth(depth, params), params)
    if len(pairs) % 2:
        raise ValueError(f'depth profile must be pairs [time s, depth m, ...], got an odd '
                         f'number of values ({len(pairs)})')
    return DepthProfile(pairs[0::2], pairs[1::2], params)
