"""graph.process_group: the child leads its own group; stop reaches the whole group."""
import os
import signal
import subprocess
import sys
import time

import pytest

from assist_bringup.graph import process_group

#: [s] how long a child may take to exit on a signal: generous, since a loaded machine may take
#: seconds to start and unwind an interpreter (the tests assert how it exits, not how fast)
EXIT_S = 30.0
#: a child that sleeps with Python's own SIGINT handler (KeyboardInterrupt), whatever it
#: inherited: a shell's background job starts with SIGINT ignored, and so would its children
SLEEPS = ('import signal, time; signal.signal(signal.SIGINT, signal.default_int_handler); '
          'print("ready", flush=True); time.sleep(60)')
IGNORES_SIGINT = ('import signal, sys, time; signal.signal(signal.SIGINT, signal.SIG_IGN); '
                  'print("ready", flush=True); time.sleep(30)')


def _ready(proc):
    assert proc.stdout.readline().strip() == 'ready'


def _gone(pid, timeout=5.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.02)
    return False


def test_the_child_leads_a_group_of_its_own():
    proc = process_group.start([sys.executable, '-c', SLEEPS], stdout=subprocess.PIPE, text=True)
    try:
        _ready(proc)
        assert os.getpgid(proc.pid) == proc.pid != os.getpgid(0)
    finally:
        assert process_group.stop(proc, timeout=EXIT_S) == -signal.SIGINT


def test_stop_reaches_the_grandchildren():
    code = ('import signal, subprocess, sys; signal.signal(signal.SIGINT, signal.default_int_handler); '
            'p = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"]); '
            'print(p.pid, flush=True); p.wait()')
    proc = process_group.start([sys.executable, '-c', code], stdout=subprocess.PIPE, text=True)
    grandchild = int(proc.stdout.readline())
    process_group.stop(proc, timeout=EXIT_S)
    assert _gone(grandchild, EXIT_S)


def test_stop_kills_a_child_that_ignores_sigint_after_the_timeout():
    proc = process_group.start([sys.executable, '-c', IGNORES_SIGINT], stdout=subprocess.PIPE, text=True)
    _ready(proc)
    t0 = time.monotonic()
    assert process_group.stop(proc, timeout=0.3) == -signal.SIGKILL
    assert time.monotonic() - t0 >= 0.3


def test_interrupt_leaves_a_child_running_that_does_not_exit():
    proc = process_group.start([sys.executable, '-c', IGNORES_SIGINT], stdout=subprocess.PIPE, text=True)
    _ready(proc)
    try:
        assert process_group.interrupt(proc, signal.SIGINT, timeout=0.2) is None
        assert proc.poll() is None
        assert process_group.interrupt(proc, signal.SIGTERM, timeout=EXIT_S) == -signal.SIGTERM
    finally:
        process_group.stop(proc, timeout=1.0)


def test_an_exited_child_is_no_error():
    proc = process_group.start([sys.executable, '-c', 'raise SystemExit(3)'])
    proc.wait(10)
    assert process_group.signal_group(proc, signal.SIGINT) is False
    assert process_group.interrupt(proc, signal.SIGTERM, timeout=0.1) == 3
    assert process_group.stop(proc) == 3


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_stop_with_a_given_signal(sig):
    proc = process_group.start([sys.executable, '-c', SLEEPS], stdout=subprocess.PIPE, text=True)
    _ready(proc)
    assert process_group.stop(proc, timeout=EXIT_S, sig=sig) == -sig
