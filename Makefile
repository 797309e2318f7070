# Every target sets up .venv on first use (pinned requirements) and reuses it after.
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.ready

.PHONY: demo test test-unit test-process bench report build clean venv

$(STAMP): requirements.txt constraints.txt scripts/bootstrap.sh
	bash scripts/bootstrap.sh

venv: $(STAMP)

demo: $(STAMP)
	$(PY) -m assist_bringup.demo

test: $(STAMP)
	$(PY) -m pytest

# Markers from the test's path (conftest.py, pytest.ini): unit = src/*/test, process = node processes.
test-unit: $(STAMP)
	$(PY) -m pytest -m unit

test-process: $(STAMP)
	$(PY) -m pytest -m process

bench: $(STAMP)
	$(PY) tests/bench/run_all.py --out report/bench.json

report: $(STAMP)
	$(VENV)/bin/assist report --out report

build: $(STAMP)
	cd ros2_ws && ../$(VENV)/bin/colcon build --symlink-install

clean:
	rm -rf ros2_ws/build ros2_ws/install ros2_ws/log
