"""Session set-up shared by all tests: a ROS domain of this test run's own, localhost only.

The domain is taken from 1-99 with an flock held for the whole session, so two test runs side
by side (or a test run beside scripts/, which use 100-199) never hear each other.
"""
import fcntl
import os

import pytest


def _take_domain():
    for offset in range(99):
        domain = 1 + (os.getpid() + offset) % 99
        handle = open(f'/tmp/tanker_test_domain_{domain}.lock', 'w')
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.close()
            continue
        return domain, handle
    raise RuntimeError('no free ROS_DOMAIN_ID in 1-99 for this test run')


_DOMAIN, _DOMAIN_LOCK = _take_domain()
os.environ['ROS_DOMAIN_ID'] = str(_DOMAIN)
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp')


@pytest.fixture
def ros():
    """A private rclpy Context and SingleThreadedExecutor; see test/ros_harness.py."""
    from ros_harness import RosHarness
    harness = RosHarness()
    try:
        yield harness
    finally:
        harness.shutdown()
