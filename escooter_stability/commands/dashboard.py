"""
``escooter-stability dashboard``: a browser dashboard of a running node, served by bokeh.

``dashboard [--node /escooter_stability] [--port 5006] [--rate HZ] [--window S]``
serves the live page (:func:`escooter_stability.ros.dashboard.live_document`: the
eigenvalues in the complex plane, the self-stable speed band with the current speed,
the margin and speed over the last ``--window`` seconds, the verdict and the
parameters' summary) at ``http://127.0.0.1:PORT/``, updated ``--rate`` times a second
from the latest results (so it never falls behind). ``dashboard --explore DIR`` serves
the page of an exploration run instead (marginals and pairwise maps,
:mod:`escooter_stability.plotting.explore_dashboard`) at ``/explore``, without ROS.

The server listens on 127.0.0.1 only (there is no option to change that; reach it
from elsewhere through an SSH tunnel). ``--port 0`` takes a free port. The address is
printed on standard output (``dashboard: URL``) once the server listens. Ctrl-C or
SIGTERM stops it (exit code 0). bokeh and rclpy are imported only here, when the
command runs.
"""

from __future__ import annotations

import logging
import os
import signal
import socket
import sys

from . import common

__all__ = ['LOOPBACK', 'register']

LOOPBACK = '127.0.0.1'


def register(sub, shared) -> None:
    """Add the ``dashboard`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser('dashboard', parents=[shared],
                       help='browser dashboard of a running node (bokeh, on 127.0.0.1), '
                       'or of an exploration run (--explore)')
    p.add_argument('--node', default='/escooter_stability',
                   help='full name of the node (default /escooter_stability)')
    p.add_argument('--port', type=int, default=5006,
                   help='port on 127.0.0.1 (default 5006; 0 for a free one)')
    p.add_argument('--rate', type=float, default=20.0,
                   help='page updates per second (default 20)')
    p.add_argument('--window', type=float, default=30.0,
                   help='seconds of margin and speed shown (default 30)')
    p.add_argument('--explore', metavar='DIR', help='serve the page of this exploration '
                   'run (explore --out DIR) at /explore instead')
    p.set_defaults(func=cmd_dashboard)


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((LOOPBACK, 0))
        return s.getsockname()[1]


def _check(args) -> None:
    if not 0 <= args.port <= 65535:
        raise common.InputError(f'--port must be 0-65535, got {args.port}')
    if not (args.rate > 0 and args.rate <= 100):
        raise common.InputError(f'--rate must be in (0, 100] Hz, got {args.rate:g}')
    if not args.window > 0:
        raise common.InputError(f'--window must be positive, got {args.window:g}')
    if not args.node.startswith('/'):
        raise common.InputError(f'--node takes the full name (/escooter_stability), got '
                                f'{args.node!r}')
    if args.explore is not None and not os.path.isfile(os.path.join(args.explore,
                                                                    '_run.json')):
        raise common.InputError(f'--explore {args.explore}: not an exploration run '
                                '(no _run.json; make one with explore --out)')


def _explore_app(path):
    from ..exploration.dataset import read_dataset
    from ..plotting.explore_dashboard import explore_document
    try:
        frame, meta = read_dataset(path)
    except (OSError, ValueError) as exc:
        raise common.InputError(f'--explore {path}: {exc}') from None
    names = [axis['name'] for axis in meta['design']['axes']]
    if not len(frame):
        raise common.InputError(f'--explore {path}: no finished partition yet')
    title = f"{meta['run']['preset']}: {len(frame)} samples"
    return '/explore', lambda doc: explore_document(doc, frame, names, title)


def cmd_dashboard(args) -> int:
    """Serve the page until Ctrl-C or SIGTERM."""
    _check(args)
    try:
        from bokeh.application import Application
        from bokeh.application.handlers.function import FunctionHandler
        from bokeh.server.server import Server
    except ImportError:
        raise common.RunError('the dashboard needs bokeh: pip install bokeh (see '
                              'requirements.txt)') from None
    feed = None
    if args.explore is not None:
        route, make = _explore_app(args.explore)
    else:
        from ..ros.dashboard import DashboardFeed, live_document
        feed = DashboardFeed(args.node, args.window)
        route = '/'

        def make(doc):
            live_document(doc, feed, rate=args.rate)
    port = args.port or _free_port()
    try:
        server = Server({route: Application(FunctionHandler(make))}, address=LOOPBACK,
                        port=port, num_procs=1,
                        allow_websocket_origin=[f'{LOOPBACK}:{port}', f'localhost:{port}'])
        # A closed page's updates fail until bokeh drops its session (15 s): not news.
        logging.getLogger('bokeh.server.views.ws').setLevel(logging.ERROR)
        server.start()
    except OSError as exc:
        if feed is not None:
            feed.close()
        raise common.RunError(f'cannot listen on {LOOPBACK}:{port}: '
                              f'{exc.strerror or exc}') from None
    print(f'dashboard: http://{LOOPBACK}:{port}{route}', flush=True)
    loop = server.io_loop

    def stop(signum, frame):
        loop.add_callback_from_signal(loop.stop)
    previous = signal.signal(signal.SIGTERM, stop)
    try:
        loop.start()
    except KeyboardInterrupt:
        pass
    finally:
        signal.signal(signal.SIGTERM, previous)
        server.stop()
        if feed is not None:
            feed.close()
    print(f'{common.PROG}: dashboard stopped', file=sys.stderr)
    return 0
