"""
Linear stability analysis of an e-scooter multibody model, as a ROS 2 package.

Implements A.G. Agúndez, D. García-Vallejo and E. Freire, "An electric kick scooter
multibody model: equations of motion and linear stability analysis", Multibody System
Dynamics (2024), open access (CC BY 4.0).  Equation numbers in the docstrings are the
paper's.
"""

__version__ = '0.1.0'
