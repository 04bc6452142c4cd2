"""
Body B from a deck and a yeadon rider (ROS-free; yeadon is imported only to build one).

:mod:`.mass_properties` combines parts into B by the parallel-axis theorem;
:mod:`.human` builds, scales and poses a yeadon rider in B's frame.
"""

from .mass_properties import combine, MassProperties, model_tensor, RiderError

__all__ = ['combine', 'MassProperties', 'model_tensor', 'RiderError']
