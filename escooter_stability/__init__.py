"""
Linear stability analysis of an e-scooter multibody model, as a ROS 2 package.

Implements A.G. Agúndez, D. García-Vallejo and E. Freire, "An electric kick scooter
multibody model: equations of motion and linear stability analysis", Multibody System
Dynamics (2024), open access (CC BY 4.0).  Equation numbers in the docstrings are the
paper's.

The layout is the architecture. :data:`LAYERS` lists the parts from the bottom up; a
module imports only from its own layer and the layers below it (``test/test_layering.py``
walks the tree and fails on any other edge, and on the rules of each part's docstring:
rclpy only under ``ros/`` and never in ``ros/core/``, sympy only in ``symbolic/``,
matplotlib only in ``plotting/``, the batched twins never imported by the one-set code,
nothing importing ``cli``).
"""

__version__ = '0.1.0'

#: The parts of the package from the bottom layer up; the parts of one tuple are one
#: layer (they may import each other, without cycles).
LAYERS = (
    ('specs',),
    ('rider',),
    ('parameters',),
    ('model',),
    ('symbolic',),             # build time only: nothing at run time imports it
    ('analysis', 'simulation'),
    ('analysis.batched', 'turning'),
    ('exploration',),
    ('plotting',),
    ('ros.core',),
    ('generate_params',),
    ('ros',),
    ('commands',),
    ('cli',),
)
