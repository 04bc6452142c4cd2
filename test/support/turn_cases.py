"""Vehicles and turns shared by the steady-turn tests."""

import functools

from escooter_stability.parameters import preset
from escooter_stability.turning import TurnSolver

ALPHA = {'handlebar.inertia_scale': 0.1}
#: Elliptic tori (the exact Eq. 7 profile matters) and circular tori (the oracle's).
ELLIPTIC = {f'{w}_wheel.{k}': v for w in ('rear', 'front')
            for k, v in (('torus_aspect_ratio', 0.1), ('ellipse_aspect_ratio', 0.8))}
CIRCULAR = {f'{w}_wheel.{k}': v for w in ('rear', 'front')
            for k, v in (('torus_aspect_ratio', 0.3), ('ellipse_aspect_ratio', 1.0))}
SUSPENDED = {'suspension.enabled': True}

VEHICLES = {
    'bicycle': lambda: preset('meijaard2007-bicycle'),
    'es2-hoop': lambda: preset('seat-exs-es2', **ALPHA),
    'es2-torus': lambda: preset('seat-exs-es2', **ALPHA, **CIRCULAR),
    'es2-elliptic-suspended': lambda: preset('seat-exs-es2', **ALPHA, **ELLIPTIC,
                                             **SUSPENDED),
    'es2-full': lambda: preset('seat-exs-es2-full', **ALPHA),
}


@functools.lru_cache(maxsize=None)
def solver(name):
    """Return the (cached) TurnSolver of vehicle ``name``."""
    return TurnSolver(VEHICLES[name]())
