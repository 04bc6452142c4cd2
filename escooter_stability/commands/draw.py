"""``escooter-stability draw --plot FILE``: a side view of the vehicle to scale."""

from __future__ import annotations

from .. import cli

__all__ = ['register']


def cmd_draw(args) -> int:
    """Draw the parameter set of ``--preset`` and ``--set`` to ``--plot``."""
    p = cli._parameters(args)
    title = f'{args.preset} {" ".join(args.set or [])}'.strip()
    cli._plot('draw_vehicle', p, args.plot, module='drawing', title=title)
    print(f'wrote {args.plot}')
    return 0


def register(sub, common) -> None:
    """Add the ``draw`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser('draw', parents=[common],
                       help='side view to scale: wheels, steer axis, trail, centres of '
                       'mass and inertia ellipses')
    p.add_argument('--plot', metavar='PNG', required=True, help='write the drawing here')
    p.set_defaults(func=cmd_draw)
