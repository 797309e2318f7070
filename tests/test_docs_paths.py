"""Every repository path named in README.md and docs/**/*.md exists.

What counts as a named path, outside code blocks (fenced or indented: those are commands,
whose arguments are often outputs):

- a Markdown link or image target (``[text](target)``), resolved from the page's own folder as
  a Markdown viewer does; web addresses and ``#anchors`` are not paths;
- a backticked span without spaces whose first part is a top-level entry of the repository, a
  package or a folder inside a package (``src/…``, ``docs/…``, ``assist_robot/driver_state.py``,
  ``config/graphs/feeding.yaml``, ``eval/contacts.py``), or a file name with an extension
  (``hand_kalman.py``);
- plain text starting with a top-level folder (``docs/safety.md``, ``tests/faults/``).

A path relative to the repository root must exist as written; a shorter one (from inside a
package) must be the tail of some path in the repository, and a bare file name the name of
some file. ``<placeholder>`` and ``*`` match any name, ``{a,b}`` each of its choices.
Outputs that a run writes (``report/``, ``bags/``, a build) and placeholders in capitals
(``DIR/metadata.yaml``) are skipped. One failure lists every missing path.
"""
from __future__ import annotations

import fnmatch
import itertools
import os
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: Written by a run, not kept in the repository.
GENERATED_PREFIXES = ('report/', 'bags/', 'out/', 'build/', 'install/', 'log/', '.venv',
                      'ros2_ws/build', 'ros2_ws/install', 'ros2_ws/log')
#: File names a run writes into its output folder.
GENERATED_NAMES = {'results.csv', 'summary.json', 'bench.json', 'faults.md', 'sweep.md',
                   'demo_runs.json', 'metadata.yaml', 'transport_paths.png', 'transport_qr_grid.png'}
#: Folders never searched for the files a page names.
PRUNE = {'.git', '.venv', '__pycache__', '.pytest_cache', '.hypothesis', 'node_modules'}
#: Output folders at the root of the checkout (a package may hold a folder of the same name).
PRUNE_AT_ROOT = {'report', 'bags', 'build', 'install', 'log'}
EXTENSIONS = ('py', 'md', 'yaml', 'yml', 'json', 'png', 'txt', 'sh', 'toml', 'cfg', 'xml', 'ini',
              'csv', 'mcap', 'Dockerfile', 'launch.py')

LINK = re.compile(r'!?\[[^\]]*\]\(([^)\s]+)(?:\s+"[^"]*")?\)')
TICKED = re.compile(r'`([^`\s]+)`')
PLAIN = re.compile(r'(?<![\w/.`-])((?:docs|src|tests|scripts|docker|ros2_ws)/[\w./<>{},*+-]*)')
FILE_NAME = re.compile(r'^[\w.+-]+\.(?:%s)$' % '|'.join(re.escape(e) for e in EXTENSIONS))


def _pages() -> list[Path]:
    return [ROOT / 'README.md', *sorted((ROOT / 'docs').rglob('*.md'))]


def _repo_paths() -> tuple[set[str], set[str]]:
    """All files and folders of the work tree, relative to the root with '/'."""
    files, dirs = set(), set()
    for top, subdirs, names in os.walk(ROOT):
        rel = Path(top).relative_to(ROOT).as_posix()
        subdirs[:] = [d for d in subdirs if d not in PRUNE and not d.endswith('.egg-info')
                      and not (rel == '.' and d in PRUNE_AT_ROOT)]
        if rel != '.':
            dirs.add(rel)
        for n in names:
            files.add(n if rel == '.' else f'{rel}/{n}')
    return files, dirs


FILES, DIRS = _repo_paths()
ALL = FILES | DIRS
TOP = {p.split('/')[0] for p in ALL}
PACKAGES = {p.split('/')[1] for p in DIRS if p.startswith('src/') and p.count('/') == 1}
INNER_DIRS = {p.rsplit('/', 1)[-1] for p in DIRS if p.startswith('src/') and p.count('/') >= 2}


def _prose(text: str) -> str:
    """The page without fenced or indented code blocks."""
    out, fenced = [], False
    for line in text.splitlines():
        if line.lstrip().startswith('```'):
            fenced = not fenced
            continue
        if fenced or line.startswith('    ') and not line.lstrip().startswith(('-', '|', '*')):
            continue
        out.append(line)
    return '\n'.join(out)


def _expand(path: str) -> list[str]:
    """``{a,b}`` into each choice; ``<name>`` into ``*``."""
    path = re.sub(r'<[^>]*>', '*', path)
    parts = re.split(r'(\{[^}]*\})', path)
    choices = [p[1:-1].split(',') if p.startswith('{') else [p] for p in parts]
    return [''.join(c) for c in itertools.product(*choices)]


def _clean(token: str) -> str:
    return token.strip().rstrip('.,:;)').split('#')[0]


def _skipped(path: str) -> bool:
    return (not path or path.startswith(('/', '~', '$', 'http:', 'https:', 'mailto:'))
            or path.startswith(GENERATED_PREFIXES) or '...' in path or '…' in path
            or re.match(r'[A-Z]{2,}(?:/|_\d)', path) is not None
            or path.rsplit('/', 1)[-1] in GENERATED_NAMES)


def _exists_from_root(path: str) -> bool:
    return any(fnmatch.filter(ALL, p.rstrip('/')) for p in _expand(path))


def _exists_anywhere(path: str) -> bool:
    """``path`` is the tail of some repository path (a path from inside a package)."""
    pool = DIRS if path.endswith('/') else FILES if '/' not in path else ALL
    for p in _expand(path):
        p = p.rstrip('/')
        if fnmatch.filter(pool, p) or fnmatch.filter(pool, '*/' + p):
            return True
    return False


def _is_repo_path(token: str) -> bool:
    if '/' in token:
        return token.split('/')[0] in TOP | PACKAGES | INNER_DIRS
    return bool(FILE_NAME.match(token))


def missing_paths() -> list[str]:
    missing = []
    for page in _pages():
        text = _prose(page.read_text(encoding='utf-8'))
        name = page.relative_to(ROOT).as_posix()
        for target in (_clean(m) for m in LINK.findall(text)):
            if _skipped(target):
                continue
            rel = os.path.normpath(os.path.join(os.path.dirname(name), target)).replace(os.sep, '/')
            if rel.startswith('..') or not _exists_from_root(rel):
                missing.append(f'{name}: link ({target})')
        for token in {_clean(m) for m in TICKED.findall(text)}:
            if _skipped(token) or not _is_repo_path(token):
                continue
            if token.split('/')[0] in TOP and '/' in token:
                ok = _exists_from_root(token)
            else:
                ok = _exists_anywhere(token)
            if not ok:
                missing.append(f'{name}: `{token}`')
        for token in {_clean(m) for m in PLAIN.findall(re.sub(r'`[^`]*`', '', text))}:
            if not _skipped(token) and not _exists_from_root(token):
                missing.append(f'{name}: {token}')
    return sorted(set(missing))


def test_every_named_path_exists():
    missing = missing_paths()
    assert not missing, (f'{len(missing)} paths named in README.md or docs/ do not exist:\n  '
                         + '\n  '.join(missing))


def test_the_check_finds_a_missing_path():
    assert _exists_from_root('src/assist_common/assist_common/config/tasks/<task>.yaml')
    assert not _exists_from_root('src/assist_bringup/assist_bringup/config/tasks/<task>.yaml')
    assert _exists_anywhere('assist_common/params/{base,feeding}.py')
    assert not _exists_anywhere('assist_bringup/params/')
    assert _is_repo_path('assist_bringup/params/') and not _is_repo_path('std_msgs/Header')
    assert _skipped('report/eval/feeding/') and _skipped('DIR/metadata.yaml')
