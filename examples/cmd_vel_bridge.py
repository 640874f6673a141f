#!/usr/bin/env python3
"""A ROS 2 `cmd_vel` bridge for `gait drive --input stdin` (docs/DRIVE.md).

With ROS 2 (rclpy) installed, it subscribes to /cmd_vel (geometry_msgs/Twist)
and writes one drive command a line to its standard output:

    python3 examples/cmd_vel_bridge.py | gait drive --input stdin

ROS's base frame is x forward, y left, z up; gaitscript's trunk frame is x
right, y forward. So forward_mm_s = linear.x, right_mm_s = -linear.y (both
m/s to mm/s), and turn_deg_s = angular.z (counter-clockwise in both).

Without rclpy (or with --stdin) it reads "linear_x linear_y angular_z" lines
instead, which is how the test drives it.
"""

import json
import math
import sys


def command(linear_x, linear_y, angular_z):
    """One drive command from a Twist's parts (m/s, m/s, rad/s)."""
    return {
        "forward_mm_s": round(linear_x * 1000.0, 3),
        "right_mm_s": round(-linear_y * 1000.0, 3),
        "turn_deg_s": round(math.degrees(angular_z), 3),
    }


def emit(c):
    print(json.dumps(c), flush=True)


def from_stdin():
    for line in sys.stdin:
        if line.strip():
            emit(command(*(float(v) for v in line.split())))


def from_ros():
    import rclpy
    from geometry_msgs.msg import Twist

    rclpy.init()
    node = rclpy.create_node("gait_drive_bridge")
    node.create_subscription(
        Twist,
        "cmd_vel",
        lambda t: emit(command(t.linear.x, t.linear.y, t.angular.z)),
        10,
    )
    rclpy.spin(node)


if __name__ == "__main__":
    if "--stdin" in sys.argv:
        from_stdin()
    else:
        try:
            import rclpy  # noqa: F401
        except ImportError:
            from_stdin()
        else:
            from_ros()
