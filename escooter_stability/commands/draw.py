"""``escooter-stability draw --plot FILE``: a side view of the vehicle to scale."""

from __future__ import annotations

from . import common

__all__ = ['register']


def cmd_draw(args) -> int:
    """Draw the parameter set of ``--preset`` and ``--set`` to ``--plot``."""
    p = common.parameter_set(args)
    title = f'{args.preset} {" ".join(args.set or [])}'.strip()
    from ..plotting.drawing import draw_vehicle
    common.plot(draw_vehicle, p, args.plot, title=title)
    print(f'wrote {args.plot}')
    return 0


def register(sub, shared) -> None:
    """Add the ``draw`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser('draw', parents=[shared],
                       help='side view to scale: wheels, steer axis, trail, centres of '
                       'mass and inertia ellipses')
    p.add_argument('--plot', metavar='PNG', required=True, help='write the drawing here')
    p.set_defaults(func=cmd_draw)
