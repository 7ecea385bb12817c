"""Mamdani fuzzy inference engine with an exact centroid, and the paper's heading controller.

This module is the ROS-free core of ``fuzzy_autopilot``; it never imports ROS (the installed
share directory is looked up through ``ament_index_python`` lazily, only when the source tree
has no controller files).

Engine
------
:class:`MamdaniFIS` evaluates a Mamdani fuzzy inference system with any number of inputs and
one or more outputs:

* membership functions: ``trimf``, ``trapmf``, ``left_shoulder``, ``right_shoulder``
  (:mod:`fuzzy_autopilot.membership`; vertical edges ``a == b`` / ``c == d`` allowed);
* AND = ``min`` (or ``prod``), OR = ``max``, NOT = ``1 - mu``; rule weights in [0, 1];
* implication ``min`` (clipping) or ``prod`` (scaling); aggregation ``max``;
* defuzzification ``centroid``: the centroid ``int z mu(z) dz / int mu(z) dz`` of the
  aggregated output set over the output range, computed **exactly**: the aggregate is piecewise
  linear, so the range is split at every point where it may change slope (membership-function
  vertices, crossings of two MF edges, points where an edge meets a clip level, and for ``prod``
  implication the crossings of two scaled edges) and both integrals are evaluated in closed
  form on each linear segment. There is no sampling error; only floating-point rounding.
* defuzzification ``centroid_discrete``: MATLAB Fuzzy Logic Toolbox style; the aggregate is
  sampled at ``points`` (default 101) evenly spaced values ``z_i`` over the output range and the
  output is ``sum(mu_i z_i) / sum(mu_i)``.

Inputs outside their range are **saturated** (clamped) to the range before fuzzification; every
saturation is counted (:attr:`MamdaniFIS.saturation_counts`, :attr:`MamdaniFIS.last_diagnostics`,
``evaluate(..., return_diagnostics=True)``). NaN or infinite inputs raise :class:`ValueError`
naming the input. When no rule fires (or the aggregate has zero area) an output takes its
``default`` value, which is the centre of the output range unless the controller file sets
another one (MATLAB's convention); this is counted in :attr:`MamdaniFIS.no_fire_count`.

Controller files
----------------
:func:`load` reads a YAML controller file (schema in ``docs/fuzzy_controller.md``) and returns a
:class:`MamdaniFIS`; :func:`paper_controller` loads the shipped controller of Pathan, Unar and
Memon (``config/controllers/paper_printed.yaml`` or ``paper_corrected.yaml``).
"""
from __future__ import annotations

import dataclasses
import itertools
import math
import os
from pathlib import Path
from typing import Iterable, Mapping, Sequence

import numpy as np

from .membership import MembershipFunction

__all__ = [
    'AND_METHODS', 'OR_METHODS', 'IMPLICATION_METHODS', 'AGGREGATION_METHODS',
    'DEFUZZIFICATION_METHODS', 'PAPER_VARIANTS', 'CONFIG_DIR_ENV',
    'Variable', 'Rule', 'Diagnostics', 'MamdaniFIS',
    'load', 'from_dict', 'to_dict', 'dump', 'paper_controller', 'controllers_dir',
    'find_controller_file',
]

#: Supported AND operators (t-norms).
AND_METHODS = ('min', 'prod')
#: Supported OR operators (s-norms).
OR_METHODS = ('max',)
#: Supported implication operators.
IMPLICATION_METHODS = ('min', 'prod')
#: Supported aggregation operators.
AGGREGATION_METHODS = ('max',)
#: Supported defuzzification methods.
DEFUZZIFICATION_METHODS = ('centroid', 'centroid_discrete')
#: Default number of sample points of ``centroid_discrete`` (MATLAB's default).
DEFAULT_POINTS = 101
#: Variants of :func:`paper_controller` and their files.
PAPER_VARIANTS = {'printed': 'paper_printed.yaml', 'corrected': 'paper_corrected.yaml'}
#: Environment variable that overrides the directory of the controller files.
CONFIG_DIR_ENV = 'FUZZY_AUTOPILOT_CONFIG_DIR'

_INF = math.inf


# ----------------------------------------------------------------------------------------------
# data model


@dataclasses.dataclass(frozen=True)
class Variable:
    """A linguistic variable: name, range (universe of discourse) and terms.

    Attributes
    ----------
    name : str
        Variable name, e.g. ``'heading_error'``.
    range : tuple of float
        ``(lo, hi)`` with ``lo < hi``, in ``unit``. Inputs are saturated to it; outputs are
        defuzzified over it.
    terms : tuple of MembershipFunction
        The linguistic terms, in order (their order is the MATLAB MF index minus one).
    unit : str
        Unit of the variable inside the FIS (informative, e.g. ``'rad'``).
    default : float or None
        Outputs only: value returned when no rule fires; ``None`` means the range centre.
    """

    name: str
    range: tuple
    terms: tuple
    unit: str = ''
    default: float | None = None

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f'variable name must be a non-empty string, got {self.name!r}')
        try:
            lo, hi = (float(v) for v in self.range)
        except (TypeError, ValueError):
            raise ValueError(f'variable {self.name!r}: range must be [lo, hi], '
                             f'got {self.range!r}') from None
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise ValueError(f'variable {self.name!r}: range must be finite, got {[lo, hi]}')
        if not lo < hi:
            raise ValueError(f'variable {self.name!r}: empty range, need lo < hi, got {[lo, hi]}')
        object.__setattr__(self, 'range', (lo, hi))
        terms = tuple(self.terms)
        if not terms:
            raise ValueError(f'variable {self.name!r}: needs at least one term')
        for t in terms:
            if not isinstance(t, MembershipFunction):
                raise ValueError(f'variable {self.name!r}: terms must be MembershipFunction, '
                                 f'got {t!r}')
        names = [t.name for t in terms]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f'variable {self.name!r}: duplicate term names {dup}')
        object.__setattr__(self, 'terms', terms)
        if self.default is not None:
            d = float(self.default)
            if not (math.isfinite(d) and lo <= d <= hi):
                raise ValueError(f'variable {self.name!r}: default {self.default!r} must be a '
                                 f'finite value within the range {[lo, hi]}')
            object.__setattr__(self, 'default', d)

    @property
    def term_names(self) -> tuple:
        """Names of the terms, in order."""
        return tuple(t.name for t in self.terms)

    def term_index(self, name: str) -> int:
        """Index of the term called ``name`` (ValueError if unknown)."""
        for i, t in enumerate(self.terms):
            if t.name == name:
                return i
        raise ValueError(f'variable {self.name!r} has no term {name!r} '
                         f'(terms: {", ".join(self.term_names)})')

    @property
    def centre(self) -> float:
        """Centre of the range."""
        return 0.5 * (self.range[0] + self.range[1])


@dataclasses.dataclass(frozen=True)
class Rule:
    """One rule ``IF <antecedents> THEN <consequents>`` with a weight.

    Attributes
    ----------
    antecedents : tuple of (int, int, bool)
        ``(input_index, term_index, negated)``; inputs not listed are "don't care".
    consequents : tuple of (int, int)
        ``(output_index, term_index)``.
    connective : str
        ``'and'`` or ``'or'``: how the antecedents combine.
    weight : float
        Rule weight in [0, 1]; the firing strength is multiplied by it.
    """

    antecedents: tuple
    consequents: tuple
    connective: str = 'and'
    weight: float = 1.0

    def __post_init__(self):
        if self.connective not in ('and', 'or'):
            raise ValueError(f"rule connective must be 'and' or 'or', got {self.connective!r}")
        w = float(self.weight)
        if not (math.isfinite(w) and 0.0 <= w <= 1.0):
            raise ValueError(f'rule weight must be in [0, 1], got {self.weight!r}')
        object.__setattr__(self, 'weight', w)
        object.__setattr__(self, 'antecedents',
                           tuple((int(i), int(t), bool(n)) for i, t, n in self.antecedents))
        object.__setattr__(self, 'consequents',
                           tuple((int(o), int(t)) for o, t in self.consequents))
        if not self.antecedents:
            raise ValueError('rule needs at least one antecedent')
        if not self.consequents:
            raise ValueError('rule needs at least one consequent')
        ins = [i for i, _, _ in self.antecedents]
        if len(set(ins)) != len(ins):
            raise ValueError(f'rule uses an input twice: {self.antecedents}')
        outs = [o for o, _ in self.consequents]
        if len(set(outs)) != len(outs):
            raise ValueError(f'rule uses an output twice: {self.consequents}')


@dataclasses.dataclass(frozen=True)
class Diagnostics:
    """What happened in one evaluation.

    Attributes
    ----------
    inputs_saturated : int
        Number of inputs that were outside their range and were saturated to it.
    saturated_inputs : tuple of str
        Names of those inputs.
    inputs_used : tuple of float
        The crisp inputs after saturation (unit of each input).
    rules_fired : int
        Number of rules with a non-zero firing strength.
    no_rule_fired : tuple of bool
        Per output: True if the output took its default (empty aggregate).
    """

    inputs_saturated: int
    saturated_inputs: tuple
    inputs_used: tuple
    rules_fired: int
    no_rule_fired: tuple


# ----------------------------------------------------------------------------------------------
# output-range cells for the exact centroid


def _output_cells(var: Variable) -> tuple:
    """Split the output range into cells on which every output MF is linear.

    Cell boundaries: the range ends, every MF vertex inside the range and every crossing of two
    MF edges. Returns a tuple of ``(x0, x1, ((term, slope, offset), ...))`` with only the terms
    that are not identically zero on the cell; on the open cell ``mu_term(z) = slope z + offset``.
    """
    lo, hi = var.range

    def lines(x0, x1):
        out = []
        h = x1 - x0
        p, q = x0 + h / 3.0, x0 + 2.0 * h / 3.0
        for j, mf in enumerate(var.terms):
            mp, mq = mf(p), mf(q)
            s = (mq - mp) / (q - p)
            o = mp - s * p
            if s * x0 + o <= 0.0 and s * x1 + o <= 0.0:
                continue
            if s == 0.0:
                o = mp          # exact constant (0 < mu <= 1)
            out.append((j, s, o))
        return out

    points = {lo, hi}
    for mf in var.terms:
        points.update(v for v in mf.vertices() if lo < v < hi)
    base = sorted(points)
    for x0, x1 in zip(base, base[1:]):
        ls = lines(x0, x1)
        for (_, s1, o1), (_, s2, o2) in itertools.combinations(ls, 2):
            if s1 != s2:
                z = (o2 - o1) / (s1 - s2)
                if x0 < z < x1:
                    points.add(z)
    final = sorted(points)
    cells = []
    for x0, x1 in zip(final, final[1:]):
        if x1 > x0:
            cells.append((x0, x1, tuple(lines(x0, x1))))
    return tuple(cells)


# ----------------------------------------------------------------------------------------------
# the engine


class MamdaniFIS:
    """A Mamdani fuzzy inference system (see the module docstring for the semantics).

    Parameters
    ----------
    inputs : sequence of Variable
        Input variables, in the order of :meth:`evaluate`'s arguments.
    outputs : sequence of Variable
        Output variables (one or more).
    rules : sequence of Rule
        The rule base (indices refer to ``inputs``/``outputs`` and their terms).
    and_method : {'min', 'prod'}
        T-norm of AND antecedents.
    or_method : {'max'}
        S-norm of OR antecedents.
    implication : {'min', 'prod'}
        Clipping (``min``) or scaling (``prod``) of a consequent set by the firing strength.
    aggregation : {'max'}
        Aggregation of the implied sets of one output.
    defuzzification : {'centroid', 'centroid_discrete'}
        Exact centroid, or MATLAB-like centroid on ``points`` samples.
    points : int
        Samples of ``centroid_discrete`` over the output range (>= 2; default 101).
    name : str
        Name of the system.
    input_gains : sequence of float, optional
        Scaling applied by :meth:`evaluate_scaled` (and by the autopilot wrapper) to each
        physical input before the FIS: ``fis_input = gain * physical_input``. Default 1.
    output_gain : float
        ``physical_output = output_sign * output_gain * fis_output``. Default 1.
    output_sign : {+1, -1}
        See ``output_gain``. Default +1.
    units : mapping, optional
        Free-form unit information (e.g. the physical units of the scaled quantities).
    description : str
        Free text (source of the controller, notes).

    Notes
    -----
    :meth:`evaluate` and :meth:`evaluate_batch` return the **raw** FIS output (the centroid in
    the output variable's unit), before gain and sign; those are only applied by
    :meth:`evaluate_scaled` (and the ROS wrapper).
    """

    def __init__(self, inputs: Sequence[Variable], outputs: Sequence[Variable],
                 rules: Sequence[Rule], and_method: str = 'min', or_method: str = 'max',
                 implication: str = 'min', aggregation: str = 'max',
                 defuzzification: str = 'centroid', points: int = DEFAULT_POINTS,
                 name: str = 'fis', input_gains: Sequence[float] | None = None,
                 output_gain: float = 1.0, output_sign: float = 1.0,
                 units: Mapping | None = None, description: str = ''):
        self.inputs = tuple(inputs)
        self.outputs = tuple(outputs)
        self.rules = tuple(rules)
        self.name = str(name)
        self.description = str(description)
        self.units = dict(units or {})
        if not self.inputs:
            raise ValueError('a FIS needs at least one input')
        if not self.outputs:
            raise ValueError('a FIS needs at least one output')
        names = [v.name for v in self.inputs + self.outputs]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f'duplicate variable names {dup}')
        for label, value, allowed in (('and_method', and_method, AND_METHODS),
                                      ('or_method', or_method, OR_METHODS),
                                      ('implication', implication, IMPLICATION_METHODS),
                                      ('aggregation', aggregation, AGGREGATION_METHODS),
                                      ('defuzzification', defuzzification,
                                       DEFUZZIFICATION_METHODS)):
            if value not in allowed:
                raise ValueError(f'{label} must be one of {", ".join(allowed)}; got {value!r}')
        self.and_method = and_method
        self.or_method = or_method
        self.implication = implication
        self.aggregation = aggregation
        self.defuzzification = defuzzification
        if isinstance(points, bool) or int(points) != points or points < 2:
            raise ValueError(f'points must be an integer >= 2, got {points!r}')
        self.points = int(points)
        if not self.rules:
            raise ValueError('the rule base is empty')
        for k, rule in enumerate(self.rules):
            if not isinstance(rule, Rule):
                raise ValueError(f'rule {k + 1}: expected a Rule, got {rule!r}')
            for i, t, _ in rule.antecedents:
                if not 0 <= i < len(self.inputs):
                    raise ValueError(f'rule {k + 1}: input index {i} out of range')
                if not 0 <= t < len(self.inputs[i].terms):
                    raise ValueError(f'rule {k + 1}: input {self.inputs[i].name!r} has no '
                                     f'term index {t}')
            for o, t in rule.consequents:
                if not 0 <= o < len(self.outputs):
                    raise ValueError(f'rule {k + 1}: output index {o} out of range')
                if not 0 <= t < len(self.outputs[o].terms):
                    raise ValueError(f'rule {k + 1}: output {self.outputs[o].name!r} has no '
                                     f'term index {t}')
        gains = [1.0] * len(self.inputs) if input_gains is None else list(input_gains)
        if len(gains) != len(self.inputs):
            raise ValueError(f'input_gains needs {len(self.inputs)} values, got {len(gains)}')
        gains = [float(g) for g in gains]
        if not all(math.isfinite(g) and g != 0.0 for g in gains):
            raise ValueError(f'input_gains must be finite and non-zero, got {gains}')
        self.input_gains = tuple(gains)
        og = float(output_gain)
        if not (math.isfinite(og) and og > 0.0):
            raise ValueError(f'output_gain must be finite and > 0, got {output_gain!r}')
        self.output_gain = og
        if output_sign not in (1, -1):
            raise ValueError(f'output_sign must be +1 or -1, got {output_sign!r}')
        self.output_sign = float(output_sign)
        self._compile()
        self.reset_counters()

    # -- public properties ---------------------------------------------------------------------

    @property
    def input_names(self) -> tuple:
        """Names of the inputs, in argument order."""
        return tuple(v.name for v in self.inputs)

    @property
    def output_names(self) -> tuple:
        """Names of the outputs, in order."""
        return tuple(v.name for v in self.outputs)

    @property
    def input_ranges(self) -> tuple:
        """``((lo, hi), ...)`` of the inputs, in argument order (saturation limits)."""
        return tuple(v.range for v in self.inputs)

    @property
    def last_diagnostics(self) -> Diagnostics | None:
        """:class:`Diagnostics` of the last scalar :meth:`evaluate` call (None before any)."""
        state = self._last
        if state is None:
            return None
        xs, sat, fired, nofire = state
        names = tuple(v.name for v, s in zip(self.inputs, sat) if s)
        return Diagnostics(len(names), names, tuple(xs), fired, tuple(nofire))

    @property
    def last_inputs_saturated(self) -> int:
        """Number of inputs saturated in the last scalar :meth:`evaluate` call."""
        return 0 if self._last is None else sum(self._last[1])

    def reset_counters(self) -> None:
        """Zero the cumulative counters (:attr:`saturation_counts`, :attr:`no_fire_count`,
        :attr:`evaluation_count`)."""
        self._sat_counts = [0] * len(self.inputs)
        self._no_fire = 0
        self._evaluations = 0
        self._last = None

    @property
    def saturation_counts(self) -> dict:
        """Cumulative number of saturations per input name (scalar and batch evaluations)."""
        return {v.name: n for v, n in zip(self.inputs, self._sat_counts)}

    @property
    def total_saturations(self) -> int:
        """Cumulative number of saturated inputs, all inputs together."""
        return sum(self._sat_counts)

    @property
    def no_fire_count(self) -> int:
        """Cumulative number of output evaluations that returned the default (no rule fired)."""
        return self._no_fire

    @property
    def evaluation_count(self) -> int:
        """Cumulative number of evaluated input vectors (scalar calls plus batch rows)."""
        return self._evaluations

    def __repr__(self) -> str:
        return (f'MamdaniFIS(name={self.name!r}, inputs={self.input_names}, '
                f'outputs={self.output_names}, rules={len(self.rules)}, '
                f'defuzzification={self.defuzzification!r})')

    # -- compilation ---------------------------------------------------------------------------

    def _compile(self) -> None:
        self._in = tuple((v.range[0], v.range[1],
                          tuple((mf.a, mf.b, mf.c, mf.d, mf.rise, mf.fall) for mf in v.terms))
                         for v in self.inputs)
        self._n_in = len(self.inputs)
        self._names = self.input_names
        self._defaults = tuple(v.centre if v.default is None else v.default
                               for v in self.outputs)
        self._n_terms_out = tuple(len(v.terms) for v in self.outputs)
        # rules: a hash table for "grid" rules (AND, every input named, no NOT), a list otherwise
        grid: dict = {}
        general = []
        for rule in self.rules:
            cons = tuple((o, t, rule.weight) for o, t in rule.consequents)
            if rule.weight == 0.0:
                continue
            if (rule.connective == 'and' and len(rule.antecedents) == self._n_in
                    and not any(n for _, _, n in rule.antecedents)):
                key = [0] * self._n_in
                for i, t, _ in rule.antecedents:
                    key[i] = t
                grid.setdefault(tuple(key), []).extend(cons)
            else:
                general.append((rule.connective, rule.antecedents, cons))
        self._grid = {k: tuple(v) for k, v in grid.items()}
        self._general = tuple(general)
        self._prod_and = self.and_method == 'prod'
        self._prod_imp = self.implication == 'prod'
        self._cells = tuple(_output_cells(v) for v in self.outputs)
        self._discrete = self.defuzzification == 'centroid_discrete'
        self._z = tuple(np.linspace(v.range[0], v.range[1], self.points) for v in self.outputs)
        self._mu_z = tuple(np.array([mf.evaluate_array(z) for mf in v.terms])
                           for v, z in zip(self.outputs, self._z))
        # batch tables: per cell the terms, lines and the candidate break points needed
        self._bcells = tuple(tuple(self._batch_cell(x0, x1, ts) for x0, x1, ts in cells if ts)
                             for cells in self._cells)

    def _batch_cell(self, x0: float, x1: float, terms: tuple) -> tuple:
        """Precomputed data of one output cell for :meth:`_batch_exact`.

        Candidate break points, as pairs ``(j, k)`` of positions in ``terms``: for ``min``
        implication the point where line j meets clip level k. A crossing of line j with the
        level of a line k that lies below j on the whole cell can never be a corner of the
        aggregate (line j is then above line k >= level k wherever it is active), so only
        ``j == k`` and lines j at or below line k are kept. For ``prod`` every pair of scaled
        lines may cross.
        """
        idx = tuple(j for j, _, _ in terms)
        S = tuple(s for _, s, _ in terms)
        Q = tuple(q for _, _, q in terms)
        mid = 0.5 * (x0 + x1)
        if self._prod_imp:
            pairs = tuple(itertools.combinations(range(len(terms)), 2))
        else:
            pairs = tuple((j, k) for j in range(len(terms)) if S[j] != 0.0
                          for k in range(len(terms))
                          if j == k or S[j] * mid + Q[j] <= S[k] * mid + Q[k])
        return x0, x1, idx, S, Q, pairs

    # -- scalar evaluation ---------------------------------------------------------------------

    def _fuzzify(self, inputs):
        """Saturated crisp inputs, saturation flags, full and sparse membership lists."""
        if len(inputs) != self._n_in:
            raise ValueError(f'{self.name}: expected {self._n_in} inputs {self._names}, '
                             f'got {len(inputs)}')
        xs = []
        sat = []
        full = []
        active = []
        for i in range(self._n_in):
            x = inputs[i]
            try:
                x = float(x)
            except (TypeError, ValueError):
                raise ValueError(f'input {self._names[i]!r} must be a finite number, '
                                 f'got {x!r}') from None
            if not -_INF < x < _INF:
                raise ValueError(f'input {self._names[i]!r} must be a finite number, got {x!r}')
            lo, hi, traps = self._in[i]
            if x < lo:
                x = lo
                sat.append(True)
                self._sat_counts[i] += 1
            elif x > hi:
                x = hi
                sat.append(True)
                self._sat_counts[i] += 1
            else:
                sat.append(False)
            xs.append(x)
            mus = []
            act = []
            t = 0
            for a, b, c, d, ri, fa in traps:
                if b <= x <= c:
                    m = 1.0
                    act.append((t, m))
                elif a < x < b:
                    m = (x - a) * ri
                    act.append((t, m))
                elif c < x < d:
                    m = (d - x) * fa
                    act.append((t, m))
                else:
                    m = 0.0
                mus.append(m)
                t += 1
            full.append(mus)
            active.append(act)
        return xs, sat, full, active

    def _strengths(self, full, active):
        """Clip levels (max firing strength) per output and term; number of rules fired."""
        levels = [[0.0] * n for n in self._n_terms_out]
        fired = 0
        grid = self._grid
        prod = self._prod_and
        if grid:
            if self._n_in == 2:
                a0, a1 = active
                for t0, m0 in a0:
                    for t1, m1 in a1:
                        entry = grid.get((t0, t1))
                        if entry is None:
                            continue
                        if prod:
                            s = m0 * m1
                        else:
                            s = m0 if m0 < m1 else m1
                        for o, j, wgt in entry:
                            fired += 1
                            v = s * wgt
                            row = levels[o]
                            if v > row[j]:
                                row[j] = v
            else:
                for combo in itertools.product(*active):
                    entry = grid.get(tuple(t for t, _ in combo))
                    if entry is None:
                        continue
                    if prod:
                        s = 1.0
                        for _, m in combo:
                            s *= m
                    else:
                        s = min(m for _, m in combo)
                    for o, j, wgt in entry:
                        fired += 1
                        v = s * wgt
                        row = levels[o]
                        if v > row[j]:
                            row[j] = v
        for connective, ants, cons in self._general:
            vals = [(1.0 - full[i][t]) if neg else full[i][t] for i, t, neg in ants]
            if connective == 'or':
                s = max(vals)
            elif prod:
                s = 1.0
                for v in vals:
                    s *= v
            else:
                s = min(vals)
            if s <= 0.0:
                continue
            for o, j, wgt in cons:
                v = s * wgt
                if v > 0.0:
                    fired += 1
                    row = levels[o]
                    if v > row[j]:
                        row[j] = v
        return levels, fired

    def _centroid_exact(self, o: int, w: list) -> float:
        """Exact centroid of output ``o`` for clip levels ``w`` (NaN if the area is zero).

        Per active cell: break points where an edge meets a clip level (min) or two scaled
        edges cross (prod); the aggregate is linear between them and integrated in closed form.
        """
        area = 0.0
        mom = 0.0
        prod = self._prod_imp
        for x0, x1, terms in self._cells[o]:
            act = [(w[j], s, q) for j, s, q in terms if w[j] > 0.0]
            if not act:
                continue
            pts = [x0, x1]
            if prod:
                if len(act) > 1:
                    for (w1, s1, q1), (w2, s2, q2) in itertools.combinations(act, 2):
                        den = w1 * s1 - w2 * s2
                        if den != 0.0:
                            z = (w2 * q2 - w1 * q1) / den
                            if x0 < z < x1:
                                pts.append(z)
            else:
                for _, s, q in act:
                    if s != 0.0:
                        for lv, _, _ in act:
                            z = (lv - q) / s
                            if x0 < z < x1:
                                pts.append(z)
            if len(pts) > 2:
                pts.sort()
            z0 = f0 = None
            for z in pts:
                f = 0.0
                if prod:
                    for lv, s, q in act:
                        v = lv * (s * z + q)
                        if v > f:
                            f = v
                else:
                    for lv, s, q in act:
                        v = s * z + q
                        if v > lv:
                            v = lv
                        if v > f:
                            f = v
                if z0 is not None:
                    h = z - z0
                    area += (f0 + f) * h
                    mom += h * (z0 * (f0 + f0 + f) + z * (f0 + f + f))
                z0, f0 = z, f
        area *= 0.5
        if area <= 0.0:
            return math.nan
        return mom / 6.0 / area

    def _centroid_discrete(self, o: int, w: list) -> float:
        """``sum(mu z) / sum(mu)`` on the ``points`` samples (NaN if the sum is zero)."""
        mu = self._mu_z[o]
        agg = None
        for j, lv in enumerate(w):
            if lv > 0.0:
                imp = mu[j] * lv if self._prod_imp else np.minimum(mu[j], lv)
                agg = imp if agg is None else np.maximum(agg, imp)
        if agg is None:
            return math.nan
        total = float(agg.sum())
        if total <= 0.0:
            return math.nan
        return float(agg @ self._z[o]) / total

    def _named(self, inputs: tuple, named: dict) -> tuple:
        """Positional inputs completed by keyword inputs (by input name)."""
        values = list(inputs)
        for name in self._names[len(values):]:
            if name not in named:
                raise ValueError(f'{self.name}: missing input {name!r} (inputs: '
                                 f'{", ".join(self._names)})')
            values.append(named.pop(name))
        if named:
            raise ValueError(f'{self.name}: unknown or repeated input(s) {sorted(named)} '
                             f'(inputs: {", ".join(self._names)})')
        return tuple(values)

    def evaluate(self, *inputs: float, return_diagnostics: bool = False, **named: float):
        """Evaluate the FIS for one crisp input vector.

        Parameters
        ----------
        *inputs : float
            One crisp value per input, in :attr:`input_names` order, in the unit of each input
            variable (for the paper controller: heading error in rad, heading-rate error in
            rad/s). Values outside an input's range are saturated to the range (counted).
        **named : float
            Inputs may also be given by name, e.g.
            ``evaluate(heading_error=0.1, heading_rate_error=0.0)``.
        return_diagnostics : bool
            If True, also return a :class:`Diagnostics`.

        Returns
        -------
        float or tuple of float
            The defuzzified output (a tuple if the FIS has several outputs), in the unit of the
            output variable, before any gain or sign. An output for which no rule fired takes its
            default (the centre of its range unless the file sets ``default``). With
            ``return_diagnostics`` a pair ``(output, Diagnostics)``.

        Raises
        ------
        ValueError
            Wrong number of inputs, or an input that is not a finite number (the message names
            the input).
        """
        if named:
            inputs = self._named(inputs, named)
        xs, sat, full, active = self._fuzzify(inputs)
        levels, fired = self._strengths(full, active)
        self._evaluations += 1
        results = []
        nofire = []
        for o, w in enumerate(levels):
            if self._discrete:
                u = self._centroid_discrete(o, w)
            else:
                u = self._centroid_exact(o, w)
            if u != u:
                u = self._defaults[o]
                self._no_fire += 1
                nofire.append(True)
            else:
                nofire.append(False)
            results.append(u)
        self._last = (xs, sat, fired, nofire)
        out = results[0] if len(results) == 1 else tuple(results)
        if return_diagnostics:
            return out, self.last_diagnostics
        return out

    __call__ = evaluate

    def clip_levels(self, *inputs: float) -> list:
        """Aggregated firing strength of every output term (list per output, term order).

        With ``min`` implication this is the clip level of each consequent set. Inputs are
        saturated as in :meth:`evaluate` (the counters are updated).
        """
        xs, sat, full, active = self._fuzzify(inputs)
        return self._strengths(full, active)[0]

    def aggregate(self, inputs: Sequence[float], z, output: int = 0) -> np.ndarray:
        """Aggregated output membership ``mu(z)`` for crisp ``inputs`` at the points ``z``."""
        levels = self.clip_levels(*inputs)[output]
        z = np.asarray(z, dtype=float)
        agg = np.zeros(z.shape)
        for mf, lv in zip(self.outputs[output].terms, levels):
            if lv > 0.0:
                m = mf.evaluate_array(z)
                agg = np.maximum(agg, m * lv if self._prod_imp else np.minimum(m, lv))
        return agg

    def evaluate_scaled(self, *physical_inputs: float, **named: float) -> float:
        """``output_sign * output_gain * FIS(input_gains * physical_inputs)`` (first output).

        Parameters
        ----------
        *physical_inputs : float
            Physical inputs (for the paper controller: heading error in rad, heading-rate error
            in rad/s); each is multiplied by its input gain before :meth:`evaluate`.

        Returns
        -------
        float
            The physical command (for the paper controller: rudder command in rad, model sign).
            Inputs may also be given by name, as in :meth:`evaluate`.
        """
        if named:
            physical_inputs = self._named(physical_inputs, named)
        if len(physical_inputs) != self._n_in:
            raise ValueError(f'{self.name}: expected {self._n_in} inputs {self._names}, '
                             f'got {len(physical_inputs)}')
        scaled = []
        for name, g, x in zip(self._names, self.input_gains, physical_inputs):
            try:
                x = float(x)
            except (TypeError, ValueError):
                raise ValueError(f'input {name!r} must be a finite number, got {x!r}') from None
            scaled.append(g * x)
        out = self.evaluate(*scaled)
        if isinstance(out, tuple):
            out = out[0]
        return self.output_sign * self.output_gain * out

    # -- batch evaluation ----------------------------------------------------------------------

    def evaluate_batch(self, values, return_diagnostics: bool = False):
        """Evaluate many input vectors at once (vectorized numpy).

        Parameters
        ----------
        values : array_like, shape (N, n_inputs)
            Row k is one input vector in :attr:`input_names` order (for the paper controller:
            column 0 heading error in rad, column 1 heading-rate error in rad/s). A 1-D array is
            accepted for a single-input FIS.
        return_diagnostics : bool
            If True, also return a dict with ``'inputs_saturated'`` (int array (N,), saturated
            inputs per row) and ``'no_rule_fired'`` (bool array (N, n_outputs)).

        Returns
        -------
        numpy.ndarray
            Shape (N,) for one output, (N, n_outputs) otherwise; equal to :meth:`evaluate` row by
            row (to rounding, within 1e-12). Saturation and no-fire counters are updated.

        Raises
        ------
        ValueError
            Wrong shape, or a non-finite value (the message names the input and the row).
        """
        X = np.asarray(values, dtype=float)
        if X.ndim == 1 and self._n_in == 1:
            X = X[:, None]
        if X.ndim != 2 or X.shape[1] != self._n_in:
            raise ValueError(f'{self.name}: values must have shape (N, {self._n_in}) with columns '
                             f'{self._names}, got shape {X.shape}')
        n = X.shape[0]
        finite = np.isfinite(X)
        if not finite.all():
            i = int(np.nonzero(~finite.all(axis=0))[0][0])
            k = int(np.nonzero(~finite[:, i])[0][0])
            raise ValueError(f'input {self._names[i]!r} must be a finite number, '
                             f'got {X[k, i]!r} in row {k}')
        nsat = np.zeros(n, dtype=int)
        mus = []
        for i, v in enumerate(self.inputs):
            lo, hi = v.range
            x = np.ascontiguousarray(X[:, i])
            s = (x < lo) | (x > hi)
            if s.any():
                x = np.clip(x, lo, hi)
                nsat += s
                self._sat_counts[i] += int(s.sum())
            mus.append(np.array([mf.evaluate_array(x) for mf in v.terms]))   # (terms, N)
        levels = [np.zeros((k, n)) for k in self._n_terms_out]                # (terms, N)
        prod = self._prod_and
        for rule in self.rules:
            if rule.weight == 0.0:
                continue
            vals = [(1.0 - mus[i][t]) if neg else mus[i][t] for i, t, neg in rule.antecedents]
            s = vals[0]
            for v in vals[1:]:
                if rule.connective == 'or':
                    s = np.maximum(s, v)
                elif prod:
                    s = s * v
                else:
                    s = np.minimum(s, v)
            if rule.weight != 1.0:
                s = s * rule.weight
            for o, j in rule.consequents:
                np.maximum(levels[o][j], s, out=levels[o][j])
        outs = []
        nofire = np.zeros((n, len(self.outputs)), dtype=bool)
        for o, W in enumerate(levels):
            if self._discrete:
                u = self._batch_discrete(o, W)
            else:
                u = self._batch_exact(o, W)
            bad = ~np.isfinite(u)
            if bad.any():
                u[bad] = self._defaults[o]
                nofire[:, o] = bad
                self._no_fire += int(bad.sum())
            outs.append(u)
        self._evaluations += n
        result = outs[0] if len(outs) == 1 else np.stack(outs, axis=1)
        if return_diagnostics:
            return result, {'inputs_saturated': nsat, 'no_rule_fired': nofire}
        return result

    def _batch_exact(self, o: int, W: np.ndarray) -> np.ndarray:
        """Exact centroids for clip levels ``W`` (terms, N), cell by cell.

        The same break points as :meth:`_centroid_exact` (minus the candidates that can never
        be corners, see :meth:`_batch_cell`). Arrays are 1-D over the rows where the cell is
        active, one per candidate point, and the few candidates of a cell are ordered by a
        compare-exchange network, which is much faster in numpy than sorting short rows.
        """
        n = W.shape[1]
        area = np.zeros(n)
        mom = np.zeros(n)
        prod = self._prod_imp
        for x0, x1, idx, S, Q, pairs in self._bcells[o]:
            act = W[idx[0]] > 0.0
            for j in idx[1:]:
                act |= W[j] > 0.0
            count = int(np.count_nonzero(act))
            if count == 0:
                continue
            rows = None if count > 0.7 * n else np.flatnonzero(act)
            Wc = [W[j] if rows is None else W[j][rows] for j in idx]
            m = len(idx)
            if prod:
                with np.errstate(divide='ignore', invalid='ignore'):
                    cand = [(Wc[k] * Q[k] - Wc[j] * Q[j]) / (Wc[j] * S[j] - Wc[k] * S[k])
                            for j, k in pairs]
            else:
                cand = [(Wc[k] - Q[j]) * (1.0 / S[j]) for j, k in pairs]
            cand = [np.where((c > x0) & (c < x1), c, x0) for c in cand]
            for i in range(1, len(cand)):                    # insertion network
                for k in range(i, 0, -1):
                    lower = np.minimum(cand[k - 1], cand[k])
                    np.maximum(cand[k - 1], cand[k], out=cand[k])
                    cand[k - 1] = lower
            pts = [x0] + cand + [x1]
            vals = []
            for z in pts:
                f = None
                for j in range(m):
                    v = S[j] * z + Q[j]
                    v = v * Wc[j] if prod else np.minimum(v, Wc[j])
                    f = v if f is None else np.maximum(f, v, out=f)
                vals.append(np.maximum(f, 0.0, out=f))       # f is a fresh array
            a_sum = 0.0
            m_sum = 0.0
            for z0, f0, z1, f1 in zip(pts[:-1], vals[:-1], pts[1:], vals[1:]):
                h = z1 - z0
                a_sum = a_sum + (f0 + f1) * h
                m_sum = m_sum + h * (z0 * (f0 + f0 + f1) + z1 * (f0 + f1 + f1))
            if rows is None:
                area += a_sum
                mom += m_sum
            else:
                area[rows] += a_sum
                mom[rows] += m_sum
        area *= 0.5
        with np.errstate(divide='ignore', invalid='ignore'):
            u = (mom / 6.0) / area
        u[~(area > 0.0)] = np.nan
        return u

    def _batch_discrete(self, o: int, W: np.ndarray, chunk: int = 8192) -> np.ndarray:
        """MATLAB-style centroids for clip levels ``W`` (terms, N), in row chunks."""
        mu = self._mu_z[o]                                   # (K, P)
        z = self._z[o]
        n = W.shape[1]
        u = np.empty(n)
        for start in range(0, n, chunk):
            Wk = W[:, start:start + chunk]
            A = np.zeros((Wk.shape[1], mu.shape[1]))
            for j in range(mu.shape[0]):
                lv = Wk[j][:, None]
                if not lv.any():
                    continue
                np.maximum(A, lv * mu[j] if self._prod_imp else np.minimum(lv, mu[j]), out=A)
            total = A.sum(axis=1)
            with np.errstate(divide='ignore', invalid='ignore'):
                part = (A @ z) / total
            part[~(total > 0.0)] = np.nan
            u[start:start + chunk] = part
        return u


# ----------------------------------------------------------------------------------------------
# YAML controller files

_TOP_KEYS = {'schema_version', 'name', 'description', 'source', 'notes', 'type', 'methods',
             'inputs', 'outputs', 'rules', 'scaling', 'units'}
_METHOD_KEYS = {'and', 'or', 'implication', 'aggregation', 'defuzzification', 'points'}
_VAR_KEYS = {'name', 'unit', 'range', 'terms', 'default', 'note'}
_TERM_KEYS = {'name', 'mf', 'params', 'note'}
_TABLE_KEYS = {'rows', 'columns', 'output', 'row_terms', 'column_terms', 'entries', 'weight'}
_RULE_KEYS = {'if', 'then', 'connective', 'weight'}
_SCALING_KEYS = {'input_gains', 'output_gain', 'output_sign'}


def _fail(where: str, message: str):
    raise ValueError(f'{where}: {message}')


def _check_keys(where: str, data, allowed: set, required: Iterable[str] = ()) -> None:
    if not isinstance(data, Mapping):
        _fail(where, f'expected a mapping, got {type(data).__name__}')
    for key in required:
        if key not in data:
            _fail(where, f'missing key {key!r}')
    unknown = sorted(str(k) for k in data if k not in allowed)
    if unknown:
        _fail(where, f'unknown key(s) {unknown} (allowed: {", ".join(sorted(allowed))})')


def _number(where: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        _fail(where, f'expected a number, got {value!r}')
    v = float(value)
    if not math.isfinite(v):
        _fail(where, f'expected a finite number, got {value!r}')
    return v


def _name(where: str, value) -> str:
    if not isinstance(value, str) or not value:
        _fail(where, f'expected a non-empty string (quote names such as NO/ON/YES), '
                     f'got {value!r}')
    return value


def _variable(where: str, data, output: bool) -> Variable:
    _check_keys(where, data, _VAR_KEYS, ('name', 'range', 'terms'))
    name = _name(f'{where}.name', data['name'])
    where = f'{where} ({name})'
    rng = data['range']
    if not isinstance(rng, Sequence) or isinstance(rng, str) or len(rng) != 2:
        _fail(f'{where}.range', f'expected [lo, hi], got {rng!r}')
    lo = _number(f'{where}.range[0]', rng[0])
    hi = _number(f'{where}.range[1]', rng[1])
    if not lo < hi:
        _fail(f'{where}.range', f'empty universe: need lo < hi, got [{lo}, {hi}]')
    terms = data['terms']
    if not isinstance(terms, list) or not terms:
        _fail(f'{where}.terms', 'expected a non-empty list of {name, mf, params}')
    mfs = []
    for k, term in enumerate(terms):
        tw = f'{where}.terms[{k}]'
        _check_keys(tw, term, _TERM_KEYS, ('name', 'mf', 'params'))
        tname = _name(f'{tw}.name', term['name'])
        kind = term['mf']
        params = term['params']
        if not isinstance(params, list):
            _fail(f'{tw} ({tname}).params', f'expected a list of numbers, got {params!r}')
        params = [_number(f'{tw} ({tname}).params[{p}]', v) for p, v in enumerate(params)]
        try:
            mfs.append(MembershipFunction(tname, kind, params))
        except ValueError as exc:
            _fail(tw, str(exc))
    default = data.get('default')
    if default is not None:
        if not output:
            _fail(where, "'default' is only allowed on outputs")
        default = _number(f'{where}.default', default)
    unit = data.get('unit', '')
    if not isinstance(unit, str):
        _fail(f'{where}.unit', f'expected a string, got {unit!r}')
    try:
        return Variable(name, (lo, hi), tuple(mfs), unit, default)
    except ValueError as exc:
        _fail(where, str(exc))


def _term_ref(where: str, var: Variable, ref) -> tuple:
    """'BN' or 'not BN' -> (term index, negated)."""
    ref = _name(where, ref)
    negated = False
    text = ref.strip()
    if text.lower().startswith('not '):
        negated, text = True, text[4:].strip()
    if text not in var.term_names:
        _fail(where, f'unknown term {text!r} of {var.name!r} (terms: {", ".join(var.term_names)})')
    return var.term_index(text), negated


def _rules(where: str, data, inputs: tuple, outputs: tuple) -> list:
    _check_keys(where, data, {'table', 'list'})
    if 'table' not in data and 'list' not in data:
        _fail(where, "needs 'table' and/or 'list'")
    in_idx = {v.name: i for i, v in enumerate(inputs)}
    out_idx = {v.name: i for i, v in enumerate(outputs)}
    rules = []
    tables = data.get('table')
    if tables is not None:
        tables = tables if isinstance(tables, list) else [tables]
        for n, table in enumerate(tables):
            tw = f'{where}.table' if len(tables) == 1 else f'{where}.table[{n}]'
            _check_keys(tw, table, _TABLE_KEYS, ('rows', 'columns', 'output', 'entries'))
            rname, cname, oname = table['rows'], table['columns'], table['output']
            for label, nm, pool in (('rows', rname, in_idx), ('columns', cname, in_idx),
                                    ('output', oname, out_idx)):
                if nm not in pool:
                    _fail(f'{tw}.{label}', f'unknown variable {nm!r} (known: {", ".join(pool)})')
            if rname == cname:
                _fail(tw, 'rows and columns must be different inputs')
            ri, ci, oi = in_idx[rname], in_idx[cname], out_idx[oname]
            rvar, cvar, ovar = inputs[ri], inputs[ci], outputs[oi]
            row_terms = table.get('row_terms', list(rvar.term_names))
            col_terms = table.get('column_terms', list(cvar.term_names))
            for label, terms, var in (('row_terms', row_terms, rvar),
                                      ('column_terms', col_terms, cvar)):
                if not isinstance(terms, list):
                    _fail(f'{tw}.{label}', f'expected a list of term names, got {terms!r}')
                for t in terms:
                    if t not in var.term_names:
                        _fail(f'{tw}.{label}', f'unknown term {t!r} of {var.name!r} '
                                               f'(terms: {", ".join(var.term_names)})')
            weight = _number(f'{tw}.weight', table.get('weight', 1.0))
            entries = table['entries']
            if not isinstance(entries, list) or len(entries) != len(row_terms):
                got = len(entries) if isinstance(entries, list) else repr(entries)
                _fail(f'{tw}.entries', f'expected {len(row_terms)} rows (one per {rname} term '
                                       f'{row_terms}), got {got}')
            for r, row in enumerate(entries):
                if not isinstance(row, list) or len(row) != len(col_terms):
                    _fail(f'{tw}.entries[{r}]', f'expected {len(col_terms)} entries (one per '
                                                f'{cname} term {col_terms}), got {row!r}')
                for c, cell in enumerate(row):
                    if cell is None:
                        continue          # no rule for this pair
                    if cell not in ovar.term_names:
                        _fail(f'{tw}.entries[{r}][{c}]',
                              f'unknown term {cell!r} of output {oname!r} '
                              f'(terms: {", ".join(ovar.term_names)})')
                    ants = ((ri, rvar.term_index(row_terms[r]), False),
                            (ci, cvar.term_index(col_terms[c]), False))
                    rules.append(Rule(tuple(sorted(ants)), ((oi, ovar.term_index(cell)),),
                                      'and', weight))
    rule_list = data.get('list')
    if rule_list is not None:
        if not isinstance(rule_list, list):
            _fail(f'{where}.list', 'expected a list of {if: ..., then: ...} rules')
        for n, item in enumerate(rule_list):
            rw = f'{where}.list[{n}]'
            _check_keys(rw, item, _RULE_KEYS, ('if', 'then'))
            cond, then = item['if'], item['then']
            if not isinstance(cond, Mapping) or not cond:
                _fail(f'{rw}.if', f'expected a mapping input: term, got {cond!r}')
            if not isinstance(then, Mapping) or not then:
                _fail(f'{rw}.then', f'expected a mapping output: term, got {then!r}')
            ants = []
            for vname, ref in cond.items():
                if vname not in in_idx:
                    _fail(f'{rw}.if', f'unknown input {vname!r} (inputs: {", ".join(in_idx)})')
                t, neg = _term_ref(f'{rw}.if.{vname}', inputs[in_idx[vname]], ref)
                ants.append((in_idx[vname], t, neg))
            cons = []
            for vname, ref in then.items():
                if vname not in out_idx:
                    _fail(f'{rw}.then', f'unknown output {vname!r} '
                                        f'(outputs: {", ".join(out_idx)})')
                t, neg = _term_ref(f'{rw}.then.{vname}', outputs[out_idx[vname]], ref)
                if neg:
                    _fail(f'{rw}.then.{vname}', 'negated consequents are not supported')
                cons.append((out_idx[vname], t))
            connective = item.get('connective', 'and')
            if connective not in ('and', 'or'):
                _fail(f'{rw}.connective', f"expected 'and' or 'or', got {connective!r}")
            weight = _number(f'{rw}.weight', item.get('weight', 1.0))
            if not 0.0 <= weight <= 1.0:
                _fail(f'{rw}.weight', f'must be in [0, 1], got {weight}')
            rules.append(Rule(tuple(sorted(ants)), tuple(cons), connective, weight))
    if not rules:
        _fail(where, 'the rule base is empty')
    return rules


def from_dict(data, source: str = '<dict>') -> MamdaniFIS:
    """Build a :class:`MamdaniFIS` from a parsed controller document (schema: see :func:`load`).

    Raises
    ------
    ValueError
        One line, prefixed with ``source`` and the location in the document, for any problem.
    """
    _check_keys(source, data, _TOP_KEYS, ('inputs', 'outputs', 'rules'))
    version = data.get('schema_version', 1)
    if version != 1:
        _fail(f'{source}: schema_version', f'only version 1 is supported, got {version!r}')
    ftype = data.get('type', 'mamdani')
    if ftype != 'mamdani':
        _fail(f'{source}: type', f"only 'mamdani' is supported, got {ftype!r}")
    methods = data.get('methods', {}) or {}
    _check_keys(f'{source}: methods', methods, _METHOD_KEYS)
    choice = {}
    for key, allowed, default in (('and', AND_METHODS, 'min'), ('or', OR_METHODS, 'max'),
                                  ('implication', IMPLICATION_METHODS, 'min'),
                                  ('aggregation', AGGREGATION_METHODS, 'max'),
                                  ('defuzzification', DEFUZZIFICATION_METHODS, 'centroid')):
        value = methods.get(key, default)
        if value not in allowed:
            _fail(f'{source}: methods.{key}', f'expected one of {", ".join(allowed)}, '
                                              f'got {value!r}')
        choice[key] = value
    points = methods.get('points', DEFAULT_POINTS)
    if isinstance(points, bool) or not isinstance(points, int) or points < 2:
        _fail(f'{source}: methods.points', f'expected an integer >= 2, got {points!r}')
    for key in ('inputs', 'outputs'):
        if not isinstance(data[key], list) or not data[key]:
            _fail(f'{source}: {key}', 'expected a non-empty list of variables')
    inputs = tuple(_variable(f'{source}: inputs[{k}]', v, False)
                   for k, v in enumerate(data['inputs']))
    outputs = tuple(_variable(f'{source}: outputs[{k}]', v, True)
                    for k, v in enumerate(data['outputs']))
    names = [v.name for v in inputs + outputs]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        _fail(source, f'duplicate variable names {dup}')
    rules = _rules(f'{source}: rules', data['rules'], inputs, outputs)
    scaling = data.get('scaling', {}) or {}
    _check_keys(f'{source}: scaling', scaling, _SCALING_KEYS)
    gains_data = scaling.get('input_gains')
    if gains_data is None:
        gains = [1.0] * len(inputs)
    elif isinstance(gains_data, Mapping):
        unknown = [k for k in gains_data if k not in [v.name for v in inputs]]
        if unknown:
            _fail(f'{source}: scaling.input_gains', f'unknown input(s) {unknown}')
        gains = [_number(f'{source}: scaling.input_gains.{v.name}', gains_data.get(v.name, 1.0))
                 for v in inputs]
    elif isinstance(gains_data, list) and len(gains_data) == len(inputs):
        gains = [_number(f'{source}: scaling.input_gains[{k}]', g)
                 for k, g in enumerate(gains_data)]
    else:
        _fail(f'{source}: scaling.input_gains',
              f'expected a mapping input: gain or a list of {len(inputs)} gains, '
              f'got {gains_data!r}')
    if any(g == 0.0 for g in gains):
        _fail(f'{source}: scaling.input_gains', f'gains must be non-zero, got {gains}')
    output_gain = _number(f'{source}: scaling.output_gain', scaling.get('output_gain', 1.0))
    if output_gain <= 0.0:
        _fail(f'{source}: scaling.output_gain', f'must be > 0 (the sign is output_sign), '
                                                f'got {output_gain}')
    sign = scaling.get('output_sign', 1)
    if isinstance(sign, bool) or sign not in (1, -1):
        _fail(f'{source}: scaling.output_sign', f'expected +1 or -1, got {sign!r}')
    units = data.get('units', {}) or {}
    if not isinstance(units, Mapping):
        _fail(f'{source}: units', f'expected a mapping, got {units!r}')
    name = data.get('name', Path(source).stem if source != '<dict>' else 'fis')
    description = data.get('description', '')
    try:
        return MamdaniFIS(inputs, outputs, rules, and_method=choice['and'],
                          or_method=choice['or'], implication=choice['implication'],
                          aggregation=choice['aggregation'],
                          defuzzification=choice['defuzzification'], points=points,
                          name=str(name), input_gains=gains, output_gain=output_gain,
                          output_sign=sign, units=units, description=str(description or ''))
    except ValueError as exc:
        _fail(source, str(exc))


def load(path) -> MamdaniFIS:
    """Load a controller file: YAML (schema in ``docs/fuzzy_controller.md``) or MATLAB ``.fis``.

    Parameters
    ----------
    path : str or os.PathLike
        A ``.yaml``/``.yml`` file (``.fis`` files are passed to
        :func:`fuzzy_autopilot.fisfile.read_fis`).

    Returns
    -------
    MamdaniFIS

    Raises
    ------
    ValueError
        Unreadable file, YAML syntax error, or an invalid controller (one line naming the file
        and the location of the problem, e.g. ``inputs[1] (heading_rate_error).terms[2]``).
    """
    path = Path(path)
    if path.suffix.lower() == '.fis':
        from .fisfile import read_fis
        return read_fis(path)
    import yaml
    try:
        text = path.read_text(encoding='utf-8')
    except OSError as exc:
        raise ValueError(f'{path}: cannot read controller file: {exc.strerror}') from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        where = f' at line {mark.line + 1}' if mark is not None else ''
        problem = getattr(exc, 'problem', None) or str(exc).splitlines()[0]
        raise ValueError(f'{path}: YAML syntax error{where}: {problem}') from None
    if data is None:
        raise ValueError(f'{path}: empty controller file')
    return from_dict(data, str(path))


def to_dict(fis: MamdaniFIS) -> dict:
    """The controller document of ``fis`` (rules in list form), loadable by :func:`from_dict`."""
    def var(v: Variable, output: bool) -> dict:
        d = {'name': v.name, 'unit': v.unit, 'range': list(v.range),
             'terms': [{'name': t.name, 'mf': t.kind, 'params': list(t.params)}
                       for t in v.terms]}
        if output and v.default is not None:
            d['default'] = v.default
        return d
    rules = []
    for r in fis.rules:
        item = {'if': {fis.inputs[i].name: ('not ' if n else '') + fis.inputs[i].terms[t].name
                       for i, t, n in r.antecedents},
                'then': {fis.outputs[o].name: fis.outputs[o].terms[t].name
                         for o, t in r.consequents}}
        if r.connective != 'and':
            item['connective'] = r.connective
        if r.weight != 1.0:
            item['weight'] = r.weight
        rules.append(item)
    methods = {'and': fis.and_method, 'or': fis.or_method, 'implication': fis.implication,
               'aggregation': fis.aggregation, 'defuzzification': fis.defuzzification}
    if fis.defuzzification == 'centroid_discrete':
        methods['points'] = fis.points
    doc = {'schema_version': 1, 'name': fis.name, 'type': 'mamdani', 'methods': methods,
           'inputs': [var(v, False) for v in fis.inputs],
           'outputs': [var(v, True) for v in fis.outputs],
           'rules': {'list': rules},
           'scaling': {'input_gains': {v.name: g for v, g in zip(fis.inputs, fis.input_gains)},
                       'output_gain': fis.output_gain, 'output_sign': int(fis.output_sign)}}
    if fis.description:
        doc['description'] = fis.description
    if fis.units:
        doc['units'] = dict(fis.units)
    return doc


def dump(fis: MamdaniFIS, path) -> None:
    """Write ``fis`` as a YAML controller file (rules in list form)."""
    import yaml
    Path(path).write_text(yaml.safe_dump(to_dict(fis), sort_keys=False), encoding='utf-8')


# ----------------------------------------------------------------------------------------------
# shipped controllers


def _candidate_dirs() -> list:
    dirs = []
    env = os.environ.get(CONFIG_DIR_ENV)
    if env:
        dirs.append(Path(env))
    here = Path(__file__).resolve().parent            # .../src/fuzzy_autopilot/fuzzy_autopilot
    dirs.append(here.parent.parent.parent / 'config' / 'controllers')   # source tree
    try:
        from ament_index_python.packages import get_package_share_directory
        dirs.append(Path(get_package_share_directory('fuzzy_autopilot')) / 'config'
                    / 'controllers')
    except Exception:  # noqa: BLE001 - no ROS, or the package is not installed
        pass
    return dirs


def controllers_dir() -> Path:
    """Directory of the shipped controller files.

    Search order: ``$FUZZY_AUTOPILOT_CONFIG_DIR`` (if set), the source tree
    (``<repo>/config/controllers``, i.e. ``../../config/controllers`` relative to the
    ``src/fuzzy_autopilot`` package), then the installed share directory
    ``<share>/fuzzy_autopilot/config/controllers`` (via ``ament_index_python``, imported lazily).

    Raises
    ------
    FileNotFoundError
        If none of them exists.
    """
    dirs = _candidate_dirs()
    for d in dirs:
        if d.is_dir():
            return d
    raise FileNotFoundError('no controller directory found; looked in '
                            + ', '.join(str(d) for d in dirs))


def find_controller_file(filename: str) -> Path:
    """Full path of the shipped controller file ``filename`` (same search order as
    :func:`controllers_dir`, first directory that has the file)."""
    dirs = _candidate_dirs()
    env = os.environ.get(CONFIG_DIR_ENV)
    for d in dirs:
        if (d / filename).is_file():
            return d / filename
        if env and d == Path(env):
            raise FileNotFoundError(f'{CONFIG_DIR_ENV}={env} has no {filename}')
    raise FileNotFoundError(f'controller file {filename} not found; looked in '
                            + ', '.join(str(d) for d in dirs))


def paper_controller(variant: str = 'corrected') -> MamdaniFIS:
    """The fuzzy heading controller of Pathan, Unar and Memon (Tables 2-6).

    Parameters
    ----------
    variant : {'printed', 'corrected'}
        ``'printed'``: the tables exactly as printed (``paper_printed.yaml``).
        ``'corrected'``: the heading-rate-error typos fixed (``paper_corrected.yaml``: BN a =
        -0.013335, BP c = 0.013335, SN b = -0.003335); see ``docs/fuzzy_controller.md``.

    Returns
    -------
    MamdaniFIS
        Inputs ``(heading_error [rad], heading_rate_error [rad/s])``, output ``rudder [rad]``.
        :meth:`MamdaniFIS.evaluate` gives the raw centroid; the scaling read from the file is
        on the attributes ``input_gains``, ``output_gain``, ``output_sign`` (-1: a positive
        rudder turns this tanker to port).

    Raises
    ------
    ValueError
        Unknown variant, or an invalid shipped file.
    FileNotFoundError
        If the controller file cannot be found.
    """
    if variant not in PAPER_VARIANTS:
        raise ValueError(f'paper_controller variant must be one of '
                         f'{", ".join(repr(v) for v in PAPER_VARIANTS)}, got {variant!r}')
    return load(find_controller_file(PAPER_VARIANTS[variant]))
