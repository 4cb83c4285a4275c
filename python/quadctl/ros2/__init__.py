"""quadctl's ROS 2 bridge (python -m quadctl ros2, docs/ros2.md): a ROS 2 node beside a running
controller, cmd_vel / mode services / paths in over LCM, odometry, joint states, IMU, contacts and
status out.

  cli.py              the command line (every option also a ROS parameter)
  environment.py      where the ROS 2 wheels' libraries are; the process environment that finds them
  node.py             the node: the LCM thread, the executor, the parameter changes
  parameters.py       the settings (options and ROS parameters) and their checks: no rclpy
  controller_view.py  what the bridge knows of the controller (mode, time, events), thread-safe
  telemetry.py        the state topics (odom, joint_states, imu, contacts, reference path, tf)
  inputs.py           cmd_vel and paths in, through the checks of `send`
  services.py         the mode requests as std_srvs/Trigger services
  diagnostics.py      quadctl/status (diagnostic_msgs/DiagnosticArray) and the refusal counts
  conversions.py      quadctl's quantities as ROS's (frames, quaternions, covariances): no rclpy
  frames.py           the frame names (REP 105) and the prefix
  urdf.py             joint names, links and joint transforms from the controller's URDF

rclpy and the message packages are imported by node.py, telemetry.py and diagnostics.py only, after
cli.py has made sure the ROS 2 wheels are there and their libraries on the path.
"""


def run(argv=None):
    """python -m quadctl ros2 [options]: see cli.py."""
    from quadctl.ros2.cli import run as _run
    return _run(argv)
