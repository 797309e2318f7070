#!/usr/bin/env bash
# Creates .venv from the pinned requirements and makes the workspace's packages
# importable from it (a .pth file listing src/<pkg>), plus the `assist` command.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
py=${PYTHON:-python3}
start=$(date +%s)
if [ ! -x .venv/bin/python ]; then
  "$py" -m venv .venv
fi
.venv/bin/python -m pip install --quiet --disable-pip-version-check \
  -r requirements.txt -c constraints.txt
site=$(.venv/bin/python -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
: > "$site/assist_workspace.pth"
for pkg in src/*/; do
  [ -f "$pkg/package.xml" ] && echo "$top/${pkg%/}" >> "$site/assist_workspace.pth"
done
cat > .venv/bin/assist <<PY
#!$top/.venv/bin/python
import sys
from assist_bringup.cli import main
if __name__ == '__main__':   # worker processes spawned from here (dask) re-import this file
    sys.exit(main())
PY
chmod +x .venv/bin/assist
# The compiled kernels (numba) are compiled once here, into their packages' __pycache__, so
# that no node start or test waits the ~10 s it takes; later processes load them in ~0.1 s.
.venv/bin/python -c 'import assist_robot.diff_ik, assist_robot.clearance'
touch .venv/.ready
echo "venv ready in $(( $(date +%s) - start )) s: $top/.venv"
