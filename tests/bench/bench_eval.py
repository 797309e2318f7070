"""`assist eval` at scale: trials per second on 1 and 2 Dask workers here (ratio), the cost
per trial of each task, and what 10⁶ trials would take on 100 workers, computed from them.
Measures only; never asserts. On a shared machine compare the ratio, not the absolute rates."""
import time

from assist_bringup.eval import runner
from assist_bringup.eval.trials import make_trials
from assist_bringup.eval.distributions import load_distribution

N_FEEDING = 300
COST_TRIALS = {'feeding': 40, 'dressing': 10, 'transport': 6, 'glass': 2}
MILLION, CLUSTER = 1_000_000, 100


def _throughput(trials, workers: int) -> tuple[float, float]:
    """Trials/s on a warm LocalCluster of ``workers`` (start-up and imports excluded), and
    the mean CPU s per trial the workers measured."""
    client = runner.local_client(workers)
    try:
        runner.run('feeding', trials[:4 * workers], client=client, progress=False, batch=1)   # warm up
        t0 = time.perf_counter()
        rows, _ = runner.run('feeding', trials, client=client, progress=False)
        wall = time.perf_counter() - t0
    finally:
        cluster = client.cluster
        client.close()
        cluster.close()
    return len(rows) / wall, sum(r['cpu_s'] for r in rows) / len(rows)


def run():
    out = []
    trials = make_trials('feeding', load_distribution('feeding'), N_FEEDING, seed=0)
    r1, cpu1 = _throughput(trials, 1)
    r2, _ = _throughput(trials, 2)
    eff = r2 / (2 * r1)
    out += [
        {'name': 'eval.feeding_trials_per_s[1 worker]', 'value': r1, 'unit': '1/s',
         'compared_with': f'{N_FEEDING} trials on a warm LocalCluster'},
        {'name': 'eval.feeding_trials_per_s[2 workers]', 'value': r2, 'unit': '1/s',
         'compared_with': f'ratio to 1 worker {r2 / r1:.2f} (ideal 2; parallel efficiency {eff:.2f})'},
        {'name': 'eval.feeding_cpu_per_trial', 'value': cpu1, 'unit': 's',
         'compared_with': 'CPU time per trial on the worker (most of it human_sim measurement noise draws)'},
    ]
    # 10^6 trials on 100 workers: each worker as fast as one here, at the efficiency measured at 2
    t_ideal = MILLION / (CLUSTER * r1)
    t_eff = MILLION / (CLUSTER * r1 * min(eff, 1.0))
    out += [
        {'name': 'eval.feeding_1e6_trials_on_100_workers[ideal]', 'value': t_ideal / 60, 'unit': 'min',
         'compared_with': '1e6 / (100 x trials/s of 1 worker here)'},
        {'name': 'eval.feeding_1e6_trials_on_100_workers[measured efficiency]', 'value': t_eff / 60, 'unit': 'min',
         'compared_with': f'same, at the 2-worker efficiency measured here ({eff:.2f})'},
    ]
    for task, n in COST_TRIALS.items():
        tr = make_trials(task, load_distribution(task), n, seed=0)
        runner.run_inline(task, tr[:1])                       # imports
        t0 = time.process_time()
        runner.run_inline(task, tr)
        c = (time.process_time() - t0) / n
        out.append({'name': f'eval.cpu_per_trial[{task}]', 'value': c, 'unit': 's',
                    'compared_with': f'{n} trials in-process; 1e6 on {CLUSTER} workers: '
                                     f'{MILLION * c / CLUSTER / 3600:.1f} h'})
    return out


if __name__ == '__main__':
    for r in run():
        print(f"{r['name']:<62} {r['value']:10.4g} {r['unit']:<4} ({r['compared_with']})")
