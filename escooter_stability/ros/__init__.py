"""
The two ROS 2 nodes and their rclpy adapters.

The only package that imports rclpy or ROS message types at module level; the
nodes are thin adapters over :mod:`.core`, which is ROS-free. :mod:`.contract` is
the one statement of what the nodes and their clients agree on (topic layouts, QoS,
status names). Importing this package itself imports no rclpy.
"""
