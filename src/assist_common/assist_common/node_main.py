"""The ``main()`` of every node: init, build, spin, and a clean stop on any signal.

- A constructor that refuses its parameters (``SystemExit`` with text, e.g.
  :class:`~assist_common.param_ranges.ParameterRefused`, or ``ValueError``) prints one line
  on stderr and exits with code 2, before spinning.
- SIGINT (once or twice: a terminal's Ctrl-C reaches every node, then ``ros2 launch``
  forwards another) and SIGTERM end the spin within one spin period (0.1 s); further
  signals are ignored while the node is torn down; the exit code is 0 and nothing is
  printed. rclpy's own signal handlers are not installed (they shut the context down under
  running timers, which is where "publisher's context is invalid" came from); SIGINT is
  handled even when the parent started the process with it ignored (``cmd &``).
- ``ASSIST_NICE`` in the environment (set by ``assist run`` and the launch files from the
  graph description's ``nice``) is applied to the process first; where the system does not
  permit it (a negative value without privileges) the node runs at normal priority and says
  so in one line.
- The node is built inside :func:`~assist_common.control_loop.deferred_start`: its
  control loops start once the constructor has returned. Just before, in a real-time node
  (``ASSIST_RT_PRIORITY`` set), the executor thread goes to ``SCHED_FIFO`` priority 1
  (:func:`~assist_common.control_loop.make_executor_realtime`: why, there).
- The DDS transport is UDP without Fast DDS's shared memory unless the environment chose
  otherwise (:mod:`assist_common.middleware`: why, and what counts as a choice).
- Teardown order: ``node.stop()`` if the node has one (its loop threads), then the
  executor, the node, the context.
"""
from __future__ import annotations

import os
import signal
import sys
import threading
from typing import Callable

from .middleware import transport_env

SPIN_PERIOD_S = 0.1
_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def spin_node(factory: Callable[[], object], args: list[str] | None = None,
              executor_factory: Callable[[], object] | None = None) -> int:
    import rclpy
    from rclpy.exceptions import ParameterException
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    from .control_loop import deferred_start, make_executor_realtime

    _apply_priority()
    os.environ.update(transport_env(os.environ))   # before rclpy.init: rcl and Fast DDS read it there
    stop = threading.Event()
    for s in _SIGNALS:
        signal.signal(s, lambda *_: stop.set())
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = executor = None
    try:
        try:
            with deferred_start():
                node = factory()
                make_executor_realtime()    # this thread spins the executor; loops start after
        except (SystemExit, ValueError, ParameterException) as exc:
            text = str(exc)
            if text and text != '0':
                print(text.splitlines()[0], file=sys.stderr, flush=True)
            return 2 if text not in ('', '0') else 0
        executor = (executor_factory or SingleThreadedExecutor)()
        executor.add_node(node)
        while not stop.is_set():
            executor.spin_once(timeout_sec=SPIN_PERIOD_S)
    except ExternalShutdownException:
        pass
    finally:
        for s in _SIGNALS:
            signal.signal(s, signal.SIG_IGN)
        if node is not None and hasattr(node, 'stop'):
            node.stop()
        if executor is not None:
            executor.shutdown(timeout_sec=1.0)
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


def _apply_priority() -> None:
    raw = os.environ.get('ASSIST_NICE', '').strip()
    if not raw:
        return
    try:
        os.nice(int(raw))
    except ValueError:
        print(f'ASSIST_NICE={raw!r} is not an integer; priority unchanged', file=sys.stderr, flush=True)
    except OSError:
        print(f'nice {raw} not permitted here; running at normal priority', file=sys.stderr, flush=True)
