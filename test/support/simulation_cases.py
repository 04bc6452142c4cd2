"""Parameter sets shared by the simulation tests."""

from escooter_stability.parameters import preset

#: Handlebar inertia scaled as in the paper's modified design (alpha = 0.1).
ALPHA = {'handlebar.inertia_scale': 0.1}
#: Elliptic torus wheels (mu = 0.1, sigma = 0.8): the exact Eq. (7) profile matters.
TORUS = {'rear_wheel.torus_aspect_ratio': 0.1, 'rear_wheel.ellipse_aspect_ratio': 0.8,
         'front_wheel.torus_aspect_ratio': 0.1, 'front_wheel.ellipse_aspect_ratio': 0.8}
SUSPENDED = {'suspension.enabled': True}
UNDAMPED = {'rear_suspension.damping': 0.0, 'front_suspension.damping': 0.0}


def es2(*changes):
    """Return the ES2 with the merged ``changes`` dicts."""
    merged = {}
    for change in changes:
        merged.update(change)
    return preset('seat-exs-es2', **merged)
