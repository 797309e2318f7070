"""``assist faults [NODE...] [--json] [--jobs N] [--report FILE]``.

Runs the fault cases of the given nodes (default: all nine), prints the tables per node
and per fault kind, writes them with the findings to ``--report`` (Markdown), and with
``--json`` prints one JSON object last: ``cases``, ``unsafe``, ``crashes``, ``unreported``
and, under ``nodes``, the same four (and more) per node. Exit 0 when no case was unsafe
and none crashed, 1 otherwise, 2 on bad arguments or a harness failure.
"""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from . import catalog, runner, table


def main(args) -> int:
    try:
        nodes = catalog.check_nodes(args.nodes)
    except ValueError as exc:
        print(f'assist: {exc}', file=sys.stderr)
        return 2
    if args.jobs < 1:
        print('assist: --jobs must be at least 1', file=sys.stderr)
        return 2
    t0 = time.monotonic()
    n = len(catalog.cases(nodes))
    print(f'assist faults: {n} cases on {", ".join(nodes)} ({args.jobs} at a time)', file=sys.stderr)
    results = runner.run(nodes, jobs=args.jobs, progress=lambda m: print(f'  {m}', file=sys.stderr))
    duration = time.monotonic() - t0
    summary = table.summarize(results)
    print(table.text(summary))
    report = Path(args.report)
    report.parent.mkdir(parents=True, exist_ok=True)
    report.write_text(table.markdown(summary, results, duration))
    print(f'report written to {report}')
    for err in summary['errors'][:3]:
        print(f'assist: harness error in {err}', file=sys.stderr)
    if args.json:
        print(json.dumps(table.contract_json(summary)))
    return table.exit_code(summary)
