"""Runs every benchmark module ``tests/bench/bench_*.py`` and writes one JSON file.

Each module has ``run() -> list[dict]`` whose items are
``{"name", "value", "unit", "compared_with"}`` (``compared_with``: the goal or
the baseline it is set against, in words, and a ratio where one applies).
Benchmarks never assert; they measure. Compare figures as ratios within one run.
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import platform
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument('--out', default='report/bench.json')
    ap.add_argument('--only', nargs='*', help='module names (bench_xxx) to run')
    args = ap.parse_args()
    results, failures = [], []
    for path in sorted(HERE.glob('bench_*.py')):
        if args.only and path.stem not in args.only:
            continue
        spec = importlib.util.spec_from_file_location(path.stem, path)
        mod = importlib.util.module_from_spec(spec)
        t0 = time.perf_counter()
        try:
            spec.loader.exec_module(mod)
            items = mod.run()
        except Exception as exc:  # a broken benchmark is reported, the others still run
            failures.append({'module': path.stem, 'error': repr(exc)})
            print(f'{path.stem}: FAILED {exc!r}', file=sys.stderr)
            continue
        for item in items:
            item.setdefault('module', path.stem)
            results.append(item)
            print(f"{item['name']:<55} {item['value']:>12.4g} {item['unit']:<8} {item.get('compared_with', '')}")
        print(f'# {path.stem}: {time.perf_counter() - t0:.1f} s', file=sys.stderr)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({'machine': {'python': platform.python_version(), 'cpu': platform.processor(),
                                           'nodes': platform.node()},
                               'results': results, 'failures': failures}, indent=2))
    print(f'{len(results)} figures written to {out}')
    return 1 if failures else 0


if __name__ == '__main__':
    sys.exit(main())
