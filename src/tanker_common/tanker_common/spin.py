"""The executor loop of every node's main()."""
from typing import Callable, Optional

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.experimental.events_executor import EventsExecutor

__all__ = ['spin']


def spin(node, done: Optional[Callable[[], bool]] = None) -> None:
    """Spin ``node`` until the context shuts down (SIGINT/SIGTERM) or ``done()`` is true.

    A node in lockstep (parameter ``lockstep`` true) runs on rclpy's C++ events executor, which
    costs about 10x less per callback than the Python one (lockstep loop 293 -> 906 steps/s,
    scripts/bench_loop.py). Free-running nodes use the Python executor: under use_sim_time the
    events executor fires ROS-clock timers at wrong times (measured: 8191 calls of a 1 s timer
    over 7131 s of /clock). Either is spun from Python in 0.1 s slices, so that rclpy's signal
    handlers end the loop (a C++ ``spin()`` never returns to Python).
    """
    lockstep = node.has_parameter('lockstep') and node.get_parameter('lockstep').value
    executor = EventsExecutor() if lockstep else SingleThreadedExecutor()
    executor.add_node(node)
    try:
        while rclpy.ok(context=node.context) and not (done is not None and done()):
            executor.spin_once(timeout_sec=0.1)
    finally:
        executor.remove_node(node)
