"""Second-order desired heading model (the paper's "desired model"). Never imports ROS.

Pathan, Unar and Memon generate the desired states of their fuzzy autopilot with a second-order
model driven by the heading command (section 3.1, Fig. 3):

.. math::

    \\ddot\\psi_d + 2 \\zeta \\omega_n \\dot\\psi_d + \\omega_n^2 \\psi_d = \\omega_n^2 \\psi_c

with the desired heading ``psi_d`` (rad), the desired yaw rate ``r_d = psi_d'`` (rad/s) and the
commanded heading ``psi_c`` (rad). In state space, ``x = [psi_d, r_d]``::

    x' = A x + B psi_c,   A = [[0, 1], [-omega_n**2, -2 zeta omega_n]],   B = [0, omega_n**2]

Discretisation
--------------
With the command held over a step of ``dt`` seconds (zero-order hold) the solution is exact::

    x(t + dt) = Phi x(t) + Gamma psi_c,   [[Phi, Gamma], [0, 1]] = expm([[A, B], [0, 0]] dt)

The exponential is computed with :func:`scipy.linalg.expm` once per distinct ``dt`` and cached.
:meth:`ReferenceModel.step` applies it in error coordinates, ``e = psi_d - target``::

    [e, r](t + dt) = Phi [e, r](t),   psi_d(t + dt) = target + e(t + dt)

which is the same map (``Gamma = (I - Phi) [1, 0]^T`` because the target is an equilibrium) and
does not lose digits when the continuous ``psi_d`` has grown after many turns.

Heading wrap
------------
``psi_d`` is kept continuous inside (it may leave [-pi, pi) after a turn across south). At each
step the command is unwrapped relative to it, ``target = psi_d + wrap(psi_c - psi_d)`` with
``wrap`` to [-pi, pi), so that a course change across north (or south) is made the short way:
from 170 deg to -170 deg the reference turns +20 deg, not -340 deg. A change of exactly 180 deg
turns to port (``wrap(pi) = -pi``). Returned headings are wrapped to [-pi, pi).

Rate and acceleration limits
----------------------------
As in Fossen's reference models (Handbook of Marine Craft Hydrodynamics and Motion Control,
2011, section 10.2.1, "saturating elements"), the desired yaw rate can be limited to
``|r_d| <= max_rate`` and the desired yaw acceleration to ``|r_d'| <= max_accel``. The model is
then nonlinear and the exact ZOH cannot be applied over a whole step. What this module does:

* With both limits ``None`` (the default) a step is one exact ZOH step, nothing else.
* With a limit set, the step is split into ``n = ceil(dt / max_substep)`` equal substeps of
  ``h = dt / n``. Each substep is first taken exactly (ZOH of the linear model, ``expm`` of ``h``,
  cached). If that exact substep respects the limits (``|r_d| <= max_rate`` at its end, and
  ``|r_d'| <= max_accel`` at both ends and on average, ``|dr_d| <= max_accel h``), it is kept, so a
  limit that never binds leaves the result equal to the exact solution (to rounding).
* Otherwise the substep is replaced by one Heun (explicit trapezoidal) step of the saturated
  model ``psi_d' = r_d``, ``r_d' = sat(omega_n^2 (target - psi_d) - 2 zeta omega_n r_d,
  max_accel)``, where an acceleration that would push ``|r_d|`` past ``max_rate`` is set to zero,
  and ``r_d`` is finally clamped to ``[-max_rate, max_rate]``. Hence at every substep boundary
  ``|r_d| <= max_rate`` and ``|r_d(t + h) - r_d(t)| <= max_accel h`` hold exactly; while a limit
  binds the trajectory is a second-order-accurate approximation (error O(h^2) per unit time) of
  the saturated model, which evolves on the time scale ``1 / omega_n`` (~330 s by default), so the
  default ``max_substep = 1 s`` is ample.

This is documented behaviour, not input clipping: the limits model what the ship can be asked
to do. A tight ``max_accel`` can make the reference overshoot (the braking it would need is
not allowed); a rate limit alone never makes a critically damped model overshoot.

Default tuning
--------------
``zeta = 1.0`` (critically damped: the desired heading never overshoots the command, as the
dashed desired responses of the paper's Figs. 4-6) and ``omega_n = 0.003 rad/s``. A critically
damped step response ``psi_d = psi_c (1 - (1 + omega_n t) exp(-omega_n t))`` is within 2 % of
the step when ``(1 + omega_n t) exp(-omega_n t) = 0.02``, i.e. at ``omega_n t = 5.834``:
1945 s for ``omega_n = 0.003 rad/s``, matching the paper's "approximately 2000 seconds to reach
the steady state" after a 45 deg command (section 5.3). The peak desired rate for a 45 deg step is
``0.785 omega_n / e = 8.7e-4 rad/s`` (0.05 deg/s) at ``t = 1 / omega_n = 333 s`` and the peak
desired acceleration ``0.785 omega_n^2 = 7.1e-6 rad/s^2`` at ``t = 0``; both are well within what
the ESSO tanker can do, so the default has no limits.
"""
from __future__ import annotations

import math
from typing import Callable, Optional, Sequence, Tuple, Union

import numpy as np
from scipy.linalg import expm

__all__ = [
    'ReferenceModel',
    'wrap_to_pi',
    'DEFAULT_OMEGA_N',
    'DEFAULT_ZETA',
    'DEFAULT_MAX_SUBSTEP',
    'step_response',
    'settling_time',
]

#: Default natural frequency (rad/s): 2 % settling in 1945 s with zeta = 1 (paper: ~2000 s).
DEFAULT_OMEGA_N = 0.003
#: Default relative damping (-): critically damped, no overshoot.
DEFAULT_ZETA = 1.0
#: Default longest substep (s) used only while a rate or acceleration limit is set.
DEFAULT_MAX_SUBSTEP = 1.0

_TWO_PI = 2.0 * math.pi
_CACHE_SIZE = 64
# relative slack on the limit checks of an exact substep (rounding of expm)
_LIMIT_SLACK = 1e-12


def wrap_to_pi(angle: float) -> float:
    """Wrap an angle to [-pi, pi).

    Parameters
    ----------
    angle : float
        Angle (rad), any finite value.

    Returns
    -------
    float
        The equivalent angle (rad) in the half-open interval [-pi, pi); an angle already in
        that interval is returned unchanged (bit for bit).
    """
    if -math.pi <= angle < math.pi:
        return float(angle)
    wrapped = math.fmod(angle + math.pi, _TWO_PI)
    if wrapped < 0.0:
        wrapped += _TWO_PI
    result = wrapped - math.pi
    # fmod can round pi - tiny up to exactly pi: keep the interval half-open
    return -math.pi if result >= math.pi else result


def _finite(value, name: str, unit: str) -> float:
    """``value`` as a float, or ValueError naming ``name`` if it is not a finite number."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(
            f'{name} must be a finite number ({unit}), got {value!r}') from None
    if not math.isfinite(number):
        raise ValueError(f'{name} must be a finite number ({unit}), got {number!r}')
    return number


def _positive(value, name: str, unit: str) -> float:
    """``value`` as a float, or ValueError naming ``name`` unless it is finite and > 0."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = math.nan
    if not (math.isfinite(number) and number > 0.0):
        raise ValueError(
            f'{name} must be a finite number > 0 ({unit}), allowed range (0, inf), '
            f'got {value!r}')
    return number


def _limit(value, name: str, unit: str) -> Optional[float]:
    """A rate/acceleration limit: None, 0 or +inf mean no limit, else a number > 0."""
    if value is None:
        return None
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = math.nan
    if number == 0.0 or number == math.inf:
        return None
    if not (math.isfinite(number) and number > 0.0):
        raise ValueError(
            f'{name} must be None (no limit), 0 (no limit) or a number > 0 ({unit}), '
            f'allowed range [0, inf], got {value!r}')
    return number


class ReferenceModel:
    """Second-order desired heading model, exact zero-order-hold discretisation.

    ``psi_d'' + 2 zeta omega_n psi_d' + omega_n^2 psi_d = omega_n^2 psi_c``, optionally with
    ``|r_d| <= max_rate`` and ``|r_d'| <= max_accel`` (see the module documentation for how the
    limits are integrated). The state starts at rest at heading 0; use :meth:`reset`.

    Parameters
    ----------
    omega_n : float, optional
        Natural frequency (rad/s), > 0. Default 0.003 rad/s (2 % settling of a step in 1945 s
        with ``zeta = 1``, the paper's ~2000 s).
    zeta : float, optional
        Relative damping ratio (dimensionless), > 0. Default 1.0 (critically damped).
    max_rate : float or None, optional
        Limit on the desired yaw rate ``|r_d|`` (rad/s), > 0; ``None`` (or 0) for no limit
        (default).
    max_accel : float or None, optional
        Limit on the desired yaw acceleration ``|r_d'|`` (rad/s^2), > 0; ``None`` (or 0) for no
        limit (default).
    max_substep : float, optional
        Longest substep (s), > 0, used only while a limit is set. Default 1.0 s.

    Raises
    ------
    ValueError
        If a parameter is not a finite number in its allowed range; the message names it.

    Examples
    --------
    >>> import math
    >>> model = ReferenceModel()
    >>> model.reset(0.0)
    >>> psi_d, r_d = model.step(math.radians(45.0), 1.0)
    """

    def __init__(self, omega_n: float = DEFAULT_OMEGA_N, zeta: float = DEFAULT_ZETA,
                 max_rate: Optional[float] = None, max_accel: Optional[float] = None,
                 max_substep: float = DEFAULT_MAX_SUBSTEP):
        self._omega_n = _positive(omega_n, 'omega_n', 'rad/s')
        self._zeta = _positive(zeta, 'zeta', 'dimensionless')
        self._max_rate = _limit(max_rate, 'max_rate', 'rad/s')
        self._max_accel = _limit(max_accel, 'max_accel', 'rad/s^2')
        self._max_substep = _positive(max_substep, 'max_substep', 's')
        w = self._omega_n
        self._a = np.array([[0.0, 1.0], [-w * w, -2.0 * self._zeta * w]])
        self._b = np.array([0.0, w * w])
        self._cache = {}
        self._psi = 0.0
        self._r = 0.0
        self._target = 0.0

    # ------------------------------------------------------------------ properties
    @property
    def omega_n(self) -> float:
        """Natural frequency (rad/s)."""
        return self._omega_n

    @property
    def zeta(self) -> float:
        """Relative damping ratio (dimensionless)."""
        return self._zeta

    @property
    def max_rate(self) -> Optional[float]:
        """Desired yaw-rate limit (rad/s), or None for no limit."""
        return self._max_rate

    @property
    def max_accel(self) -> Optional[float]:
        """Desired yaw-acceleration limit (rad/s^2), or None for no limit."""
        return self._max_accel

    @property
    def max_substep(self) -> float:
        """Longest substep (s) used while a limit is set."""
        return self._max_substep

    @property
    def limited(self) -> bool:
        """True if a rate or acceleration limit is set."""
        return self._max_rate is not None or self._max_accel is not None

    @property
    def psi_d(self) -> float:
        """Desired heading (rad), wrapped to [-pi, pi)."""
        return wrap_to_pi(self._psi)

    @property
    def psi_d_unwrapped(self) -> float:
        """Desired heading (rad), continuous (not wrapped), as kept inside."""
        return self._psi

    @property
    def r_d(self) -> float:
        """Desired yaw rate (rad/s), positive to starboard (psi increasing)."""
        return self._r

    @property
    def state(self) -> Tuple[float, float]:
        """``(psi_d, r_d)``: desired heading (rad, wrapped to [-pi, pi)), yaw rate (rad/s)."""
        return self.psi_d, self._r

    @property
    def target(self) -> float:
        """Unwrapped command (rad) used by the last step, ``psi_d + wrap(psi_c - psi_d)``."""
        return self._target

    @property
    def settling_time_2pct(self) -> float:
        """2 % settling time (s) of the unlimited model's step response (:func:`settling_time`)."""
        return settling_time(self._omega_n, self._zeta, 0.02)

    # --------------------------------------------------------------------- methods
    def reset(self, psi: float, r: float = 0.0) -> None:
        """Set the state.

        Parameters
        ----------
        psi : float
            Desired heading (rad), any finite value; kept as given (continuous) inside.
        r : float, optional
            Desired yaw rate (rad/s), finite. Default 0 (at rest).

        Raises
        ------
        ValueError
            If ``psi`` or ``r`` is not finite, or ``|r|`` exceeds ``max_rate``.
        """
        psi = _finite(psi, 'psi', 'rad')
        r = _finite(r, 'r', 'rad/s')
        if self._max_rate is not None and abs(r) > self._max_rate:
            raise ValueError(
                f'r must lie within [-max_rate, max_rate] = [{-self._max_rate}, '
                f'{self._max_rate}] rad/s, got {r!r}')
        self._psi = psi
        self._r = r
        self._target = psi

    def discretize(self, dt: float) -> Tuple[np.ndarray, np.ndarray]:
        """Exact ZOH matrices of the linear model for a step of ``dt``.

        Parameters
        ----------
        dt : float
            Step (s), > 0.

        Returns
        -------
        Phi : numpy.ndarray, shape (2, 2)
            State transition ``expm(A dt)`` (copy).
        Gamma : numpy.ndarray, shape (2,)
            Input matrix ``integral_0^dt expm(A s) ds B`` (copy).
        """
        phi, gamma = self._zoh(_positive(dt, 'dt', 's'))
        return phi.copy(), gamma.copy()

    def step(self, psi_command: float, dt: float) -> Tuple[float, float]:
        """Advance the model by ``dt`` seconds with the command held, return the new state.

        Parameters
        ----------
        psi_command : float
            Commanded heading ``psi_c`` (rad), any finite value; the reference turns the short
            way to it (``target = psi_d + wrap(psi_c - psi_d)``).
        dt : float
            Time step (s), > 0.

        Returns
        -------
        psi_d : float
            Desired heading (rad) at the end of the step, wrapped to [-pi, pi).
        r_d : float
            Desired yaw rate (rad/s) at the end of the step.

        Raises
        ------
        ValueError
            If ``psi_command`` is not finite or ``dt`` is not a finite number > 0.
        """
        command = _finite(psi_command, 'psi_command', 'rad')
        dt = _positive(dt, 'dt', 's')
        target = self._psi + wrap_to_pi(command - self._psi)
        self._target = target
        if not self.limited:
            phi, _ = self._zoh(dt)
            e, r = self._psi - target, self._r
            self._psi = target + (phi[0, 0] * e + phi[0, 1] * r)
            self._r = phi[1, 0] * e + phi[1, 1] * r
        else:
            n = max(1, math.ceil(dt / self._max_substep - 1e-9))
            h = dt / n
            for _ in range(n):
                self._limited_substep(target, h)
        return self.psi_d, self._r

    def acceleration(self, psi_command: Optional[float] = None) -> float:
        """Desired yaw acceleration ``r_d'`` (rad/s^2) of the current state.

        Parameters
        ----------
        psi_command : float, optional
            Commanded heading (rad); default: the target of the last step.

        Returns
        -------
        float
            ``omega_n^2 (target - psi_d) - 2 zeta omega_n r_d``, limited to ``max_accel`` when
            that limit is set.
        """
        if psi_command is None:
            target = self._target
        else:
            command = _finite(psi_command, 'psi_command', 'rad')
            target = self._psi + wrap_to_pi(command - self._psi)
        return self._saturated_accel(self._psi, self._r, target)

    def simulate(self, command: Union[float, Callable[[float], float]],
                 times: Sequence[float]) -> Tuple[np.ndarray, np.ndarray]:
        """Run the model over a time grid the way the lockstep node does.

        The first output is the current state (at ``times[0]``); output ``k > 0`` is
        ``step(command(times[k-1]), times[k] - times[k-1])``.

        Parameters
        ----------
        command : float or callable
            Commanded heading (rad), or a function of time (s) returning it (e.g.
            :meth:`reference_generator.schedule.HeadingSchedule.command`).
        times : sequence of float
            Strictly increasing times (s).

        Returns
        -------
        psi_d : numpy.ndarray
            Desired headings (rad, wrapped to [-pi, pi)), one per time.
        r_d : numpy.ndarray
            Desired yaw rates (rad/s), one per time.
        """
        times = [float(t) for t in times]
        fn = command if callable(command) else (lambda _t, c=float(command): c)
        psi = np.empty(len(times))
        rate = np.empty(len(times))
        for k, t in enumerate(times):
            if k > 0:
                self.step(fn(times[k - 1]), t - times[k - 1])
            psi[k], rate[k] = self.psi_d, self._r
        return psi, rate

    def __repr__(self) -> str:
        return (f'ReferenceModel(omega_n={self._omega_n!r}, zeta={self._zeta!r}, '
                f'max_rate={self._max_rate!r}, max_accel={self._max_accel!r}, '
                f'max_substep={self._max_substep!r})')

    # -------------------------------------------------------------------- internals
    def _zoh(self, dt: float) -> Tuple[np.ndarray, np.ndarray]:
        cached = self._cache.get(dt)
        if cached is None:
            m = np.zeros((3, 3))
            m[:2, :2] = self._a * dt
            m[:2, 2] = self._b * dt
            full = expm(m)
            cached = (full[:2, :2].copy(), full[:2, 2].copy())
            if len(self._cache) >= _CACHE_SIZE:
                self._cache.pop(next(iter(self._cache)))
            self._cache[dt] = cached
        return cached

    def _raw_accel(self, psi: float, r: float, target: float) -> float:
        w = self._omega_n
        return w * w * (target - psi) - 2.0 * self._zeta * w * r

    def _saturated_accel(self, psi: float, r: float, target: float) -> float:
        a = self._raw_accel(psi, r, target)
        if self._max_accel is not None:
            a = min(max(a, -self._max_accel), self._max_accel)
        if self._max_rate is not None:
            if (r >= self._max_rate and a > 0.0) or (r <= -self._max_rate and a < 0.0):
                a = 0.0
        return a

    def _exact_ok(self, r0: float, psi1: float, r1: float, target: float, h: float,
                  a0: float) -> bool:
        if self._max_rate is not None and abs(r1) > self._max_rate * (1.0 + _LIMIT_SLACK):
            return False
        if self._max_accel is not None:
            bound = self._max_accel * (1.0 + _LIMIT_SLACK)
            if abs(a0) > bound or abs(self._raw_accel(psi1, r1, target)) > bound:
                return False
            if abs(r1 - r0) > bound * h:
                return False
        return True

    def _limited_substep(self, target: float, h: float) -> None:
        psi0, r0 = self._psi, self._r
        phi, _ = self._zoh(h)
        e0 = psi0 - target
        psi1 = target + (phi[0, 0] * e0 + phi[0, 1] * r0)
        r1 = phi[1, 0] * e0 + phi[1, 1] * r0
        if self._exact_ok(r0, psi1, r1, target, h, self._raw_accel(psi0, r0, target)):
            self._psi, self._r = psi1, r1
            return
        # saturated model, one Heun step
        a0 = self._saturated_accel(psi0, r0, target)
        r_pred = self._clamp_rate(r0 + h * a0)
        psi_pred = psi0 + h * r0
        a1 = self._saturated_accel(psi_pred, r_pred, target)
        r_new = self._clamp_rate(r0 + 0.5 * h * (a0 + a1))
        self._psi = psi0 + 0.5 * h * (r0 + r_new)
        self._r = r_new

    def _clamp_rate(self, r: float) -> float:
        if self._max_rate is None:
            return r
        return min(max(r, -self._max_rate), self._max_rate)


def step_response(t, step: float, omega_n: float = DEFAULT_OMEGA_N,
                  zeta: float = DEFAULT_ZETA) -> Tuple[np.ndarray, np.ndarray]:
    """Analytic response of the unlimited model to a step from rest.

    Parameters
    ----------
    t : float or array_like
        Times since the step (s), >= 0.
    step : float
        Step size ``psi_c - psi_d(0)`` (rad).
    omega_n : float, optional
        Natural frequency (rad/s), > 0.
    zeta : float, optional
        Damping ratio (dimensionless), > 0; under-damped, critically damped and over-damped
        cases are all handled.

    Returns
    -------
    dpsi : numpy.ndarray
        ``psi_d(t) - psi_d(0)`` (rad).
    r : numpy.ndarray
        ``r_d(t)`` (rad/s).
    """
    w = _positive(omega_n, 'omega_n', 'rad/s')
    z = _positive(zeta, 'zeta', 'dimensionless')
    t = np.asarray(t, dtype=float)
    if abs(z - 1.0) < 1e-12:
        decay = np.exp(-w * t)
        frac = 1.0 - (1.0 + w * t) * decay
        rate = w * w * t * decay
    elif z < 1.0:
        wd = w * math.sqrt(1.0 - z * z)
        decay = np.exp(-z * w * t)
        frac = 1.0 - decay * (np.cos(wd * t) + z * w / wd * np.sin(wd * t))
        rate = decay * (w * w / wd) * np.sin(wd * t)
    else:
        s = w * math.sqrt(z * z - 1.0)
        p1, p2 = -z * w + s, -z * w - s
        frac = 1.0 - (p2 * np.exp(p1 * t) - p1 * np.exp(p2 * t)) / (p2 - p1)
        rate = -p1 * p2 * (np.exp(p1 * t) - np.exp(p2 * t)) / (p2 - p1)
    return step * frac, step * rate


def settling_time(omega_n: float = DEFAULT_OMEGA_N, zeta: float = DEFAULT_ZETA,
                  fraction: float = 0.02) -> float:
    """Settling time of the unlimited model's step response.

    The last time at which ``|psi_d(t) - psi_c|`` exceeds ``fraction`` of the step, found on a
    fine grid and refined with Brent's method. Independent of the step size.

    Parameters
    ----------
    omega_n : float, optional
        Natural frequency (rad/s), > 0.
    zeta : float, optional
        Damping ratio (dimensionless), > 0.
    fraction : float, optional
        Band half-width as a fraction of the step, in (0, 1). Default 0.02 (2 %).

    Returns
    -------
    float
        Settling time (s). 1944.6 s for the defaults (omega_n = 0.003 rad/s, zeta = 1).
    """
    from scipy.optimize import brentq
    w = _positive(omega_n, 'omega_n', 'rad/s')
    z = _positive(zeta, 'zeta', 'dimensionless')
    fraction = _positive(fraction, 'fraction', 'dimensionless')
    if fraction >= 1.0:
        raise ValueError(f'fraction must lie in (0, 1), got {fraction!r}')
    # the error envelope decays at least like exp(-sigma t) with sigma the slowest pole
    sigma = z * w if z <= 1.0 else w * (z - math.sqrt(z * z - 1.0))
    horizon = (math.log(1.0 / fraction) + 10.0) / sigma * 2.0
    grid = np.linspace(0.0, horizon, 200001)
    err = np.abs(step_response(grid, 1.0, w, z)[0] - 1.0) - fraction
    outside = np.nonzero(err > 0.0)[0]
    last = outside[-1]
    if last + 1 >= grid.size:
        return float(horizon)

    def f(x):
        return abs(float(step_response(x, 1.0, w, z)[0]) - 1.0) - fraction
    return float(brentq(f, grid[last], grid[last + 1], xtol=1e-9))
