#!/usr/bin/env python3
"""Rewrite the dependency lines of every src/*/package.xml from what the code imports.

    .venv/bin/python scripts/package_deps.py          # show what would change
    .venv/bin/python scripts/package_deps.py --write  # rewrite the <*_depend> lines

The rule (and the import -> rosdep key table) is tests/test_package_manifests.py's,
which fails when a manifest and the imports disagree.
"""
import importlib.util
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
spec = importlib.util.spec_from_file_location('manifests', ROOT / 'tests' / 'test_package_manifests.py')
m = importlib.util.module_from_spec(spec)
spec.loader.exec_module(m)

DEP = re.compile(r'\s*<(buildtool_depend|depend|exec_depend|test_depend)>')
write = '--write' in sys.argv
for pkg in m.PACKAGES:
    run, test = m.needed(pkg)
    path = m.SRC / pkg / 'package.xml'
    text = path.read_text()
    lines = ([f'  <buildtool_depend>ament_python</buildtool_depend>', '']
             + [f'  <exec_depend>{k}</exec_depend>' for k in sorted(run)] + ['']
             + [f'  <test_depend>{k}</test_depend>' for k in sorted(test)])
    kept = [ln for ln in text.splitlines() if not DEP.match(ln)]
    while kept[kept.index('  <export>') - 1].strip() == '':
        del kept[kept.index('  <export>') - 1]
    at = kept.index('  <export>')
    new = '\n'.join(kept[:at] + [''] + lines + [''] + kept[at:]) + '\n'
    if new != text:
        print(f'{pkg}: {"rewritten" if write else "differs"}')
        if write:
            path.write_text(new)
