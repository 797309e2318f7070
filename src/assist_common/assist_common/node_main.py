"""The ``main()`` of every node: init, build, spin, shut down cleanly.

A node whose constructor refuses its parameters (``SystemExit`` or ``ValueError``
with a message naming the key) exits with code 2 before spinning; Ctrl-C and
``SIGTERM``-driven shutdown end the spin quietly with code 0.
"""
from __future__ import annotations

from typing import Callable


def spin_node(factory: Callable[[], object], args: list[str] | None = None) -> int:
    import rclpy
    from rclpy.executors import ExternalShutdownException

    rclpy.init(args=args)
    try:
        node = factory()
    except (SystemExit, ValueError) as exc:
        print(exc, flush=True)
        rclpy.try_shutdown()
        return 2
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
