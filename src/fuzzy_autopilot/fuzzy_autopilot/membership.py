"""Piecewise-linear membership functions of the Mamdani engine.

Every supported membership function (MF) is a trapezoid ``(a, b, c, d)`` with
``a <= b <= c <= d``, where the outer points of a shoulder are infinite:

==================  =============  ====================================================
type                parameters     membership mu(x)
==================  =============  ====================================================
``trimf``           ``[a, b, c]``  0 outside (a, c), rises on (a, b), 1 at b, falls on
                                   (b, c); the trapezoid ``(a, b, b, c)``
``trapmf``          ``[a, b, c, d]`` 0 outside (a, d), rises on (a, b), 1 on [b, c],
                                   falls on (c, d)
``left_shoulder``   ``[a, b]``     1 for x <= a, falls on (a, b), 0 for x >= b; the
                                   trapezoid ``(-inf, -inf, a, b)``
``right_shoulder``  ``[a, b]``     0 for x <= a, rises on (a, b), 1 for x >= b; the
                                   trapezoid ``(a, b, +inf, +inf)``
==================  =============  ====================================================

Degenerate edges are allowed: with ``a == b`` (or ``c == d``) the edge is vertical and the
membership at the vertex is 1 (as MATLAB's ``trimf``/``trapmf``: the core ``[b, c]`` is closed);
no division by zero can occur because the sloped branches are open intervals that are empty
for a vertical edge. ``a == b == c`` is a singleton (membership 1 at one point, zero area).

The membership is evaluated as::

    b <= x <= c  ->  1
    a <  x <  b  ->  (x - a) / (b - a)
    c <  x <  d  ->  (d - x) / (d - c)
    otherwise    ->  0

Units: the parameters are in the unit of the variable the MF belongs to (for the paper
controller: rad, rad/s, rad; see ``docs/fuzzy_controller.md``). This module never imports ROS.
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np

__all__ = ['MF_TYPES', 'MembershipFunction']

#: Supported membership-function types and their number of parameters.
MF_TYPES = {'trimf': 3, 'trapmf': 4, 'left_shoulder': 2, 'right_shoulder': 2}

_INF = math.inf


class MembershipFunction:
    """A named piecewise-linear membership function (see the module docstring).

    Parameters
    ----------
    name : str
        Linguistic term, e.g. ``'BN'``.
    kind : str
        One of :data:`MF_TYPES`.
    params : sequence of float
        Breakpoints in the unit of the variable, non-decreasing, finite.

    Raises
    ------
    ValueError
        Unknown type, wrong number of parameters, non-finite or decreasing parameters.
    """

    __slots__ = ('name', 'kind', 'params', 'a', 'b', 'c', 'd', 'rise', 'fall')

    def __init__(self, name: str, kind: str, params: Sequence[float]):
        if not isinstance(name, str) or not name:
            raise ValueError(f'membership function name must be a non-empty string, got {name!r}')
        if kind not in MF_TYPES:
            raise ValueError(f'term {name!r}: unknown membership function type {kind!r}; '
                             f'supported: {", ".join(MF_TYPES)}')
        try:
            values = tuple(float(p) for p in params)
        except (TypeError, ValueError):
            raise ValueError(f'term {name!r}: {kind} parameters must be numbers, '
                             f'got {params!r}') from None
        if len(values) != MF_TYPES[kind]:
            raise ValueError(f'term {name!r}: {kind} needs {MF_TYPES[kind]} parameters, '
                             f'got {len(values)} ({list(values)})')
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f'term {name!r}: {kind} parameters must be finite, '
                             f'got {list(values)}')
        if any(v1 < v0 for v0, v1 in zip(values, values[1:])):
            letters = 'abcd'[:len(values)]
            order = ' <= '.join(letters)
            raise ValueError(f'term {name!r}: {kind} parameters must satisfy {order}, '
                             f'got {list(values)}')
        self.name = name
        self.kind = kind
        self.params = values
        if kind == 'trimf':
            a, b, d = values
            c = b
        elif kind == 'trapmf':
            a, b, c, d = values
        elif kind == 'left_shoulder':
            a = b = -_INF
            c, d = values
        else:
            a, b = values
            c = d = _INF
        self.a, self.b, self.c, self.d = a, b, c, d
        # slopes of the rising and falling edges (0 for vertical or absent edges; never used then)
        self.rise = 1.0 / (b - a) if math.isfinite(a) and b > a else 0.0
        self.fall = 1.0 / (d - c) if math.isfinite(d) and d > c else 0.0

    def __repr__(self) -> str:
        return f'MembershipFunction({self.name!r}, {self.kind!r}, {list(self.params)!r})'

    def __eq__(self, other) -> bool:
        return (isinstance(other, MembershipFunction) and self.name == other.name
                and self.kind == other.kind and self.params == other.params)

    def __hash__(self) -> int:
        return hash((self.name, self.kind, self.params))

    @property
    def trapezoid(self) -> tuple:
        """``(a, b, c, d)``, infinite for the open side of a shoulder."""
        return self.a, self.b, self.c, self.d

    def __call__(self, x: float) -> float:
        """Membership degree (0..1) of the crisp value ``x`` (unit of the variable)."""
        if self.b <= x <= self.c:
            return 1.0
        if self.a < x < self.b:
            return (x - self.a) * self.rise
        if self.c < x < self.d:
            return (self.d - x) * self.fall
        return 0.0

    def evaluate_array(self, x) -> np.ndarray:
        """Vectorized membership of an array of crisp values (same shape out).

        Equal to :meth:`__call__` element by element (to one rounding unit on sloped edges).
        """
        x = np.asarray(x, dtype=float)
        a, b, c, d = self.a, self.b, self.c, self.d
        if not math.isfinite(a):
            rise = None                              # open left side: no rising edge
        elif b > a:
            rise = (x - a) * self.rise
        else:
            rise = (x >= b).astype(float)            # vertical rising edge at a == b
        if not math.isfinite(d):
            fall = None
        elif d > c:
            fall = (d - x) * self.fall
        else:
            fall = (x <= c).astype(float)            # vertical falling edge at c == d
        if rise is None and fall is None:
            return np.ones(x.shape)
        if rise is None:
            mu = fall
        elif fall is None:
            mu = rise
        else:
            mu = np.minimum(rise, fall)
        return np.clip(mu, 0.0, 1.0)

    def vertices(self) -> tuple:
        """The finite breakpoints of the MF (where its slope may change)."""
        return tuple(v for v in (self.a, self.b, self.c, self.d) if math.isfinite(v))

    def support(self) -> tuple:
        """``(lo, hi)``: the closed hull of the points with non-zero membership (may be inf)."""
        return self.a, self.d

    def as_trapmf_params(self, lo: float, hi: float) -> tuple:
        """Finite ``trapmf`` parameters equal to this MF on ``[lo, hi]``.

        Shoulders have no finite MATLAB equivalent: their open side is replaced by a vertex one
        range width beyond ``[lo, hi]`` (membership identical on the range, which is all the
        engine ever evaluates, since inputs are saturated and outputs integrated on the range).
        """
        span = hi - lo
        a, b, c, d = self.a, self.b, self.c, self.d
        if not math.isfinite(a):
            a = b = min(lo, c) - span
        if not math.isfinite(d):
            c = d = max(hi, b) + span
        return a, b, c, d
