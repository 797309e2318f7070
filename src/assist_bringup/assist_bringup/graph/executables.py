"""Find a package's node executable the way ``ros2 run`` does, or from source.

Order: the console script colcon installed (package metadata), then the
``console_scripts`` in the package's ``setup.py`` next to its sources (the venv
case, where the workspace is on ``sys.path`` uninstalled).
"""
from __future__ import annotations

import ast
import importlib
import importlib.metadata
import importlib.util
from pathlib import Path
from typing import Callable

PACKAGES = ('assist_common', 'human_sim', 'assist_planner', 'assist_estimator', 'assist_mpc',
            'assist_robot', 'assist_bags', 'assist_bringup')


def _from_setup_py(package: str) -> dict[str, str]:
    spec = importlib.util.find_spec(package)
    if spec is None or spec.origin is None:
        return {}
    setup = Path(spec.origin).parent.parent / 'setup.py'
    if not setup.is_file():
        return {}
    for node in ast.walk(ast.parse(setup.read_text())):
        if isinstance(node, ast.Dict):
            for k, v in zip(node.keys, node.values):
                if isinstance(k, ast.Constant) and k.value == 'console_scripts':
                    items = ast.literal_eval(v)
                    return {n.strip(): t.strip() for n, t in (i.split('=', 1) for i in items)}
    return {}


def executables(package: str) -> dict[str, str]:
    """``{executable: 'module:function'}`` of one workspace package."""
    if package not in PACKAGES:
        raise LookupError(f"unknown package '{package}'; packages: {', '.join(PACKAGES)}")
    found = _from_setup_py(package)
    if not found:
        try:
            eps = importlib.metadata.distribution(package).entry_points
            found = {e.name: e.value for e in eps if e.group == 'console_scripts'}
        except importlib.metadata.PackageNotFoundError:
            pass
    return found


def resolve(package: str, executable: str) -> Callable[[], int]:
    exes = executables(package)
    if executable not in exes:
        raise LookupError(f"package '{package}' has no executable '{executable}'; "
                          f"it has: {', '.join(sorted(exes)) or 'none'}")
    module, _, func = exes[executable].partition(':')
    try:
        return getattr(importlib.import_module(module), func)
    except (ImportError, AttributeError) as exc:
        raise LookupError(f"{package}/{executable} ({exes[executable]}) is not built yet: {exc}") from None
