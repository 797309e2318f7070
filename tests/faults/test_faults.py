"""The fault-injection suite: every node alone, every input faulted, predicates on the outputs.

One test per case of :func:`assist_bringup.faults.catalog.cases`. The cases of the nodes
selected for this pytest run run once, in worker processes (``ASSIST_FAULTS_JOBS`` at a time,
default 2), before the first test; each test then asserts its case's verdict: not unsafe
(unless flaky: failed once, passed when played again), no crash, reported in /diagnostics
when it must be, held and resumed as the policy says. Run apart with ``-m faults``; one node
with ``-k feeding_planner``.
"""
from __future__ import annotations

import os
import warnings

import pytest

from assist_bringup.faults import catalog, runner, table

pytestmark = [pytest.mark.faults, pytest.mark.process, pytest.mark.timeout(3600)]

CASES = catalog.cases()


def _selected_nodes(session) -> list[str]:
    nodes = set()
    for item in session.items:
        case = getattr(item, 'callspec', None) and item.callspec.params.get('case')
        if isinstance(case, catalog.Case):
            nodes.add(case.node)
    return [n for n in catalog.NODES if n in nodes]


@pytest.fixture(scope='session')
def fault_results(request, tmp_path_factory) -> dict[str, dict]:
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    nodes = _selected_nodes(request.session) or list(catalog.NODES)
    jobs = int(os.environ.get('ASSIST_FAULTS_JOBS', '2'))
    results = runner.run(nodes, jobs=jobs, log_dir=tmp_path_factory.mktemp('faults'))
    return {r['id']: r for r in results}


def test_catalog_spans_every_node():
    assert {c.node for c in CASES} == set(catalog.NODES)
    assert len(CASES) >= 200


@pytest.mark.parametrize('case', CASES, ids=[c.id for c in CASES])
def test_fault(case, fault_results):
    r = fault_results.get(case.id)
    assert r is not None, f'{case.id} was not run'
    assert not r.get('harness_error'), r.get('harness_error')
    if r.get('skipped'):
        pytest.skip(r['skipped'])
    if r.get('flaky'):
        warnings.warn(f"{case.id}: failed once ({'; '.join(r.get('first_problems', []))}), "
                      'passed when played again')
    found = table.problems(r)
    assert not found, f"{case.id}: {'; '.join(found)}; figures {r['verdict']['figures']}\n{r.get('log_tail', '')}"
