"""spin_node in a child process: refused parameters exit 2 with one line; signals exit 0 cleanly,
calling the node's stop(); a control loop starts after the node's constructor has returned.
(tests/test_shutdown.py does the signals for every real node.)"""
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

WAIT = 60.0   # "eventually" on a loaded machine

SCRIPT = textwrap.dedent('''
    import sys
    import time

    from assist_common.node_main import spin_node
    from assist_common.param_ranges import ParameterRefused

    mode = sys.argv[1]

    def factory():
        from rclpy.node import Node
        if mode == 'refuse':
            raise ParameterRefused('[kit_node] parameter rate_hz: 0.0 refused (range); expected float in [1.0, 2000.0]')
        if mode == 'value':
            raise ValueError('first line of the reason\\nsecond line')
        if mode == 'exit0':
            raise SystemExit(0)

        from assist_common.control_loop import ControlLoop

        class KitNode(Node):
            def __init__(self):
                super().__init__('kit_node')
                self.loop = ControlLoop(500.0, self.control, 'kit', on_error=self.failed)
                time.sleep(0.02)              # construction goes on after the loop exists
                self.gain = 2.0
                self.create_timer(0.05, self.timer)

            def control(self, dt):            # reads what the constructor set after the loop
                self.loop.stats.input_age('x', 0.0 * self.gain)

            def failed(self, exc):
                print(f'loop failed: {exc!r}', file=sys.stderr, flush=True)

            def timer(self):
                if self.loop.stats.ticks > 0:
                    print('tick', flush=True)

            def stop(self):
                self.loop.stop()
                print('stopped' if not self.loop.running else 'loop still running', flush=True)
        return KitNode()

    sys.exit(spin_node(factory))
''')


@pytest.fixture
def script(tmp_path, ros_domain):
    path = tmp_path / 'kit_node.py'
    path.write_text(SCRIPT)
    return path


def _start(script, mode, ignore_sigint=False):
    def preexec():
        if ignore_sigint:
            signal.signal(signal.SIGINT, signal.SIG_IGN)
    return subprocess.Popen([sys.executable, str(script), mode], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, preexec_fn=preexec, env={**os.environ, 'PYTHONUNBUFFERED': '1'})


def _wait_tick(proc):
    end = time.monotonic() + WAIT
    while time.monotonic() < end:
        line = proc.stdout.readline()
        if line.strip() == 'tick':
            return
        if not line and proc.poll() is not None:
            break
    pytest.fail(f'node never ticked: {proc.communicate(timeout=WAIT)}')


@pytest.mark.parametrize('mode, first', [
    ('refuse', '[kit_node] parameter rate_hz: 0.0 refused (range); expected float in [1.0, 2000.0]'),
    ('value', 'first line of the reason'),
])
def test_refused_construction_exits_2_with_one_line(script, mode, first):
    proc = _start(script, mode)
    out, err = proc.communicate(timeout=WAIT)
    assert proc.returncode == 2
    assert err.splitlines() == [first], err
    assert 'Traceback' not in err + out


def test_system_exit_0_from_the_constructor_is_a_clean_exit(script):
    proc = _start(script, 'exit0')
    out, err = proc.communicate(timeout=WAIT)
    assert proc.returncode == 0 and err == ''


@pytest.mark.parametrize('signals, ignore', [
    ((signal.SIGINT,), False), ((signal.SIGINT, signal.SIGINT), False),
    ((signal.SIGTERM,), False), ((signal.SIGINT,), True)], ids=['sigint', 'double_sigint', 'sigterm', 'sigint_ignored'])
def test_signals_exit_0_and_stop_the_node(script, signals, ignore):
    proc = _start(script, 'run', ignore_sigint=ignore)
    try:
        _wait_tick(proc)
        for i, s in enumerate(signals):
            if i:
                time.sleep(0.05)
            proc.send_signal(s)
        out, err = proc.communicate(timeout=WAIT)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 0, err
    assert 'stopped' in out.splitlines()
    assert 'Traceback' not in err and err.strip() == '', err
