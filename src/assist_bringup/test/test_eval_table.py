"""The results table: CSV round trip, summary with Wilson intervals, rates per bin, curves."""
import json

import pytest

from assist_bringup.eval import curves, table
from assist_bringup.eval.stats import wilson
from assist_bringup.eval.distributions import load_distribution


def _rows(dist, n=40):
    """Synthetic feeding rows: success falls with hand speed, the option ours never collides."""
    rows = []
    for i in range(n):
        scene, opt = divmod(i, 2)[0], dist.compare.labels[i % 2]
        speed = 0.3 * (scene % 10) / 10
        ok = speed < 0.15 or opt == 'ours'
        rows.append({'trial': i, 'scene': scene, 'option': opt, 'seed': 7, 'valid': True, 'error': '',
                     'success': ok, 'completion_time_s': 10.0 + speed if ok else None,
                     'human.measurement.rate_hz': 10.0 + scene, 'human.measurement.latency_s': 0.001 * scene,
                     'human.measurement.noise_std_m': 0.0, 'human.measurement.dropout_prob': 0.0,
                     'hands.count': scene % 3, 'hands.speed_mps': speed, 'hands.frequency': 2.0,
                     'hands.ab_clearance_m': None if scene % 3 == 0 else 0.01 * scene,
                     'collision': not ok, 'clearance_m': 0.05 if ok else -0.01, 'min_clearance_hand_m': 0.05,
                     'min_clearance_head_m': 0.08, 'final_distance_m': 0.003, 'path_length_m': 0.7,
                     'escape_activations': 0, 'cpu_s': 0.01})
    rows.append({**rows[0], 'trial': n, 'scene': n, 'valid': False, 'error': 'refused', 'success': False})
    return rows


@pytest.fixture(scope='module')
def dist():
    return load_distribution('feeding')


def test_csv_round_trip_is_exact(tmp_path, dist):
    rows = _rows(dist)
    rows[3]['hands.speed_mps'] = 0.1 + 0.2          # not exactly representable: repr keeps it
    p = table.write_csv(tmp_path / 'r.csv', table.columns('feeding', dist), rows)
    back = table.read_csv(p)
    assert back == [{c: r.get(c) for c in table.columns('feeding', dist)} for r in rows]


def test_summary_counts_only_rows_that_ran(dist):
    rows = _rows(dist)
    s = table.summarize('feeding', dist, rows, seed=7, table='x.csv')
    assert list(s)[:8] == ['task', 'trials', 'seed', 'success_rate', 'success_ci95', 'collision_rate',
                           'collision_ci95', 'table']
    assert s['trials'] == 41 and s['ran'] == 40 and s['invalid'] == 1
    k = sum(r['success'] for r in rows[:40])
    assert s['success_rate'] == k / 40 and s['success_ci95'] == list(wilson(k, 40))
    assert s['by_option']['ours']['success_rate'] == 1.0
    assert s['by_option']['ours']['collision_rate'] == 0.0
    assert s['by_option']['thesis']['collision_rate'] == pytest.approx(10 / 20)   # speeds 0.15 .. 0.27
    p = s['paired']['ours_vs_thesis']
    assert p['scenes'] == 20 and p['only_ours'] == 10 and p['only_thesis'] == 0
    assert p['mean_delta_clearance_m'] == pytest.approx(10 * 0.06 / 20)
    assert s['completion_time_s']['n'] == k
    json.dumps(s)


def test_rates_per_bin(dist):
    s = table.summarize('feeding', dist, _rows(dist), seed=7)
    speed = s['bins']['hands.speed_mps']
    assert len(speed) == dist.bins and sum(e['n'] for e in speed) == 40
    assert speed[0]['success_rate'] == 1.0                 # slow hands always succeed
    assert speed[-1]['by_option']['thesis']['success_rate'] == 0.0
    assert speed[-1]['by_option']['ours']['success_rate'] == 1.0
    counts = s['bins']['hands.count']                      # integers: one bin per value
    assert [e['bin'] for e in counts] == ['0', '1', '2']
    assert sum(e['n'] for e in s['bins']['hands.ab_clearance_m']) == sum(
        1 for r in _rows(dist)[:40] if r['hands.ab_clearance_m'] is not None)


def test_markdown_and_curves(tmp_path, dist):
    rows = _rows(dist)
    s = table.summarize('feeding', dist, rows, seed=7)
    md = table.markdown('feeding', dist, s)
    assert 'prediction = `ours`' in md and 'hands.speed_mps' in md and 'Paired' in md
    paths = curves.write_all('feeding', dist, s, rows, tmp_path, names=dist.curves)
    assert len(paths) == len(dist.curves) + len(table.DISTRIBUTIONS['feeding'])   # curves and histograms
    for p in paths:
        assert p.exists() and p.read_bytes()[:4] == b'\x89PNG'
    links = curves.markdown('feeding', dist, s, 'eval/feeding', dist.curves)
    for p in paths:
        assert f'eval/feeding/{p.name}' in links
