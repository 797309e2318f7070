"""assist stop and Ctrl-C: a running task graph holds on /assist/stop, goes on after
``assist stop --resume``, and `assist run` sends the stop on Ctrl-C before it shuts down."""
import os
import re
import signal
import subprocess
import sys
import threading
import time

TIMEOUT_S = 120.0          # generous: a loaded 2-core machine
# The spoon at a fifth of its speed: the task lasts half a minute or more, longer than the stop and the
# resume may take on a loaded machine (each `assist stop` discovers the graph anew), so that
# the Ctrl-C still finds it running.
SLOW = ('--set', 'planner.gamma_max=0.02', '--set', 'planner.gamma_min=0.01')


def _assist(*args, env):
    return subprocess.run([sys.executable, '-m', 'assist_bringup.cli', *args], capture_output=True, text=True,
                          timeout=TIMEOUT_S, env=env)


def _wait(cond, timeout=TIMEOUT_S):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(0.2)
    return False


def test_assist_stop_holds_the_graph_resume_goes_on_and_ctrl_c_stops_before_shutting_down():
    env = {k: v for k, v in os.environ.items() if k != 'ROS_DOMAIN_ID'}
    run = subprocess.Popen([sys.executable, '-m', 'assist_bringup.cli', 'run', 'feeding', '--scenario',
                            'no_obstacles', '--set', 'time_limit_s=200', *SLOW, '--json'], stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True, env=env, start_new_session=True)
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(iter(run.stderr.readline, '')), daemon=True)
    reader.start()
    try:
        assert _wait(lambda: any('ROS_DOMAIN_ID=' in x for x in lines)), lines
        did = re.search(r'ROS_DOMAIN_ID=(\d+)', next(x for x in lines if 'ROS_DOMAIN_ID=' in x)).group(1)
        assert _wait(lambda: any('/assist/start published' in x for x in lines)), lines
        graph_env = {**env, 'ROS_DOMAIN_ID': did, 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
        stop = _assist('stop', env=graph_env)
        assert stop.returncode == 0, (stop.stdout, stop.stderr)
        assert 'feeding_planner: stopped' in stop.stdout and 'ik_node: stopped' in stop.stdout, stop.stdout
        resume = _assist('stop', '--resume', env=graph_env)
        assert resume.returncode == 0, (resume.stdout, resume.stderr)
        assert 'feeding_planner: resumed' in resume.stdout and 'ik_node: resumed' in resume.stdout
        os.killpg(run.pid, signal.SIGINT)
        run.wait(timeout=TIMEOUT_S)              # stderr is the reader thread's: no communicate()
    finally:
        if run.poll() is None:
            run.kill()
    reader.join(5.0)
    err = ''.join(lines)
    assert run.returncode == 130, err
    assert 'Ctrl-C: stopping the graph' in err
    stopped = next(x for x in lines if x.startswith('[assist run] stopped:'))
    assert 'feeding_planner' in stopped and 'ik_node' in stopped, stopped


def test_assist_stop_without_a_graph_says_so():
    env = {**os.environ, 'ROS_DOMAIN_ID': '231', 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
    out = subprocess.run([sys.executable, '-c', 'import sys; from assist_bringup import stop_command; '
                          'stop_command.DISCOVER_S = 1.0; from assist_bringup.cli import main; '
                          'sys.exit(main(["stop"]))'], capture_output=True, text=True, timeout=TIMEOUT_S, env=env)
    assert out.returncode == 1 and 'no task graph' in out.stderr, (out.stdout, out.stderr)
    bad = _assist('stop', '--timeout', '0', env=env)
    assert bad.returncode == 2 and '--timeout' in bad.stderr
