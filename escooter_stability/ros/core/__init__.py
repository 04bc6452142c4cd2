"""
What the nodes compute, check and report, without ROS.

Configuration checks and the candidate model, the answer to one speed, the speed
input rules, the services' work and the diagnostics text of both nodes: plain
Python, tested without a ROS graph, and never importing rclpy.
"""
