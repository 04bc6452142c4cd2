"""Linear stability analysis of an e-scooter multibody model, as a ROS 2 package."""

__version__ = '0.1.0'
