"""Agreement with independent fuzzy-logic libraries at fine resolution (within 2e-6).

* scikit-fuzzy ``skfuzzy.control.ControlSystem`` (universes sampled finely, with every MF
  vertex on a sample, so the only sampling error is at the few kinks of the aggregate);
* scikit-fuzzy low-level API (``trimf``/``interp_membership``/``defuzz``) on a very fine
  output universe, for a denser grid;
* pyfuzzylite ``Engine`` (Minimum / Maximum, ``Centroid`` with 10 000 midpoints, input
  ``lock_range`` = saturation).

Grids go beyond the universes to check the saturation semantics. Each peer is skipped only
if it cannot be imported.
"""
from pathlib import Path

import numpy as np
import pytest
import yaml

from fuzzy_autopilot import fis

ROOT = Path(__file__).resolve().parents[1]
TOL = 2e-6


def paper_doc(variant):
    return yaml.safe_load((ROOT / 'config' / 'controllers' / f'paper_{variant}.yaml').read_text())


def table_rules(doc):
    tab = doc['rules']['table']
    return [(tab['rows'], rt, tab['columns'], ct, tab['output'], tab['entries'][i][j])
            for i, rt in enumerate(tab['row_terms']) for j, ct in enumerate(tab['column_terms'])]


def grid(n_e, n_r, beyond=1.3):
    e = np.linspace(-0.4 * beyond, 0.4 * beyond, n_e)
    r = np.linspace(-0.01 * beyond, 0.01 * beyond, n_r)
    E, R = np.meshgrid(e, r, indexing='ij')
    return np.column_stack([E.ravel(), R.ravel()])


# universe steps on which every printed/corrected vertex lies (rad, rad/s, rad)
STEPS = {'heading_error': 1e-3, 'heading_rate_error': 5e-6, 'rudder': 1e-4}


def universe(var, step=None):
    lo, hi = var['range']
    n = int(round((hi - lo) / (step or STEPS[var['name']]))) + 1
    return np.linspace(lo, hi, n)


@pytest.fixture(scope='module', params=['printed', 'corrected'])
def variant(request):
    return request.param


# ---------------------------------------------------------------------------------------------
# scikit-fuzzy

@pytest.fixture(scope='module')
def skfuzzy_system():
    """One ControlSystem (its construction is slow), built for the printed controller."""
    fuzz = pytest.importorskip('skfuzzy')
    ctrl = pytest.importorskip('skfuzzy.control')
    doc = paper_doc('printed')
    ants = {}
    for v in doc['inputs']:
        ants[v['name']] = ctrl.Antecedent(universe(v), v['name'])
        for t in v['terms']:
            ants[v['name']][t['name']] = fuzz.trimf(ants[v['name']].universe, t['params'])
    out = doc['outputs'][0]
    cons = ctrl.Consequent(universe(out), out['name'], defuzzify_method='centroid')
    for t in out['terms']:
        cons[t['name']] = fuzz.trimf(cons.universe, t['params'])
    rules = [ctrl.Rule(ants[rv][rt] & ants[cv][ct], cons[ot])
             for rv, rt, cv, ct, _, ot in table_rules(doc)]
    return fuzz, ants, ctrl.ControlSystem(rules)


def test_skfuzzy_control_system(variant, skfuzzy_system):
    fuzz, ants, system = skfuzzy_system
    from skfuzzy import control as ctrl
    doc = paper_doc(variant)
    for v in doc['inputs']:                # set this variant's MFs on the shared antecedents
        for t in v['terms']:
            ants[v['name']][t['name']].mf = fuzz.trimf(ants[v['name']].universe, t['params'])
    sim = ctrl.ControlSystemSimulation(system, clip_to_bounds=True, cache=False)
    X = grid(4, 4)
    sim.input['heading_error'] = X[:, 0]
    sim.input['heading_rate_error'] = X[:, 1]
    sim.compute()
    peer = np.asarray(sim.output['rudder'], dtype=float)
    ours = fis.paper_controller(variant).evaluate_batch(X)
    np.testing.assert_allclose(ours, peer, rtol=0, atol=TOL)
    # the peer did see the variant: printed and corrected differ at this point
    e, r = 0.085, -0.0012
    sim = ctrl.ControlSystemSimulation(system, clip_to_bounds=True, cache=False)
    sim.input['heading_error'] = e
    sim.input['heading_rate_error'] = r
    sim.compute()
    assert sim.output['rudder'] == pytest.approx(fis.paper_controller(variant).evaluate(e, r),
                                                 abs=TOL)


def test_skfuzzy_defuzz_fine_universe(variant):
    fuzz = pytest.importorskip('skfuzzy')
    doc = paper_doc(variant)
    inputs = {v['name']: v for v in doc['inputs']}
    out = doc['outputs'][0]
    z = universe(out, 1e-4)
    out_mf = {t['name']: fuzz.trimf(z, t['params']) for t in out['terms']}
    in_mf = {(v['name'], t['name']): (universe(v), fuzz.trimf(universe(v), t['params']))
             for v in doc['inputs'] for t in v['terms']}
    controller = fis.paper_controller(variant)
    X = grid(6, 6)
    for e, r in X:
        crisp = {'heading_error': np.clip(e, *inputs['heading_error']['range']),
                 'heading_rate_error': np.clip(r, *inputs['heading_rate_error']['range'])}
        mu = {key: fuzz.interp_membership(u, m, crisp[key[0]]) for key, (u, m) in in_mf.items()}
        agg = np.zeros_like(z)
        for rv, rt, cv, ct, _, ot in table_rules(doc):
            w = min(mu[rv, rt], mu[cv, ct])
            if w > 0:
                agg = np.fmax(agg, np.fmin(w, out_mf[ot]))
        nz = np.flatnonzero(agg)              # the zero tails add nothing; skip them (speed)
        part = slice(max(nz[0] - 1, 0), nz[-1] + 2)
        assert controller.evaluate(e, r) == pytest.approx(
            fuzz.defuzz(z[part], agg[part], 'centroid'), abs=TOL)


# ---------------------------------------------------------------------------------------------
# pyfuzzylite

def fuzzylite_engine(fl, doc, and_method='min', implication='min'):
    norms = {'min': fl.Minimum, 'prod': fl.AlgebraicProduct}

    def terms(v):
        return [fl.Triangle(t['name'], *t['params']) for t in v['terms']]

    engine = fl.Engine(name=doc['name'])
    engine.input_variables = [
        fl.InputVariable(name=v['name'], minimum=v['range'][0], maximum=v['range'][1],
                         lock_range=True, terms=terms(v)) for v in doc['inputs']]
    out = doc['outputs'][0]
    engine.output_variables = [
        fl.OutputVariable(name=out['name'], minimum=out['range'][0], maximum=out['range'][1],
                          terms=terms(out), aggregation=fl.Maximum(),
                          defuzzifier=fl.Centroid(10000), lock_range=False)]
    block = fl.RuleBlock(conjunction=norms[and_method](), disjunction=fl.Maximum(),
                         implication=norms[implication](), activation=fl.General())
    engine.rule_blocks = [block]
    block.rules = [fl.Rule.create(f'if {rv} is {rt} and {cv} is {ct} then {ov} is {ot}', engine)
                   for rv, rt, cv, ct, ov, ot in table_rules(doc)]
    return engine


@pytest.mark.parametrize('variant,and_method,implication', [
    ('printed', 'min', 'min'), ('corrected', 'min', 'min'), ('corrected', 'prod', 'prod')])
def test_pyfuzzylite(variant, and_method, implication):
    fl = pytest.importorskip('fuzzylite')
    doc = paper_doc(variant)
    engine = fuzzylite_engine(fl, doc, and_method, implication)
    X = grid(9, 9)
    engine.input_variable('heading_error').value = X[:, 0]
    engine.input_variable('heading_rate_error').value = X[:, 1]
    engine.process()
    peer = np.asarray(engine.output_variable('rudder').value, dtype=float)
    doc['methods'].update({'and': and_method, 'implication': implication})
    ours = fis.from_dict(doc).evaluate_batch(X)
    np.testing.assert_allclose(ours, peer, rtol=0, atol=TOL)
