"""
``escooter-stability replay BAG``: judge a recorded ride offline, message by message.

``replay BAG [--topic T] [--type Odometry|TwistStamped|Float64] [--params-file YAML]
[--out FILE.csv|FILE.parquet|-] [--format text|json] [--plot PNG]``

The bag is a rosbag2 directory (MCAP or sqlite3) or one ``.mcap`` file, read with
``rosbags`` (:mod:`escooter_stability.ros.core.bags`; no ROS install needed). The speed
topic is ``--topic`` or else the only topic of a speed type; each of its messages goes
through the node's own answer path (:class:`~escooter_stability.ros.core.replay.RideJudge`:
the speed input rules, steady turns for Odometry, the eigenvalues and verdict), so the
verdicts are those the live node gives to the same messages.

The parameters are the node's: ``--preset`` and ``--set`` as elsewhere (model
parameters, and the node's analysis and turning parameters such as
``turning.enabled=false``), ``--params-file`` the node's YAML (``escooter_stability:
ros__parameters: ...``, its ``preset`` included), ``--set`` last.

Output: the timeline (:data:`~escooter_stability.ros.core.replay.COLUMNS`: time since
the first message, speed, yaw rate, verdict, margin, dominant mode, straight or turn,
the nearest boundary of the self-stable ranges and the distance to it) as CSV or
Parquet (``--out``, by the file's extension; ``-`` is CSV on standard output);
``--format json`` prints {"bag", "topic", "type", "summary", "timeline": {column:
[values]}, "units"} (NaN as null); the text format prints the summary: the time spent
outside the self-stable range and the longest such stretch. Exit codes as for every
subcommand; a missing, unreadable or corrupt bag, a bag without the topic or with the
wrong type is bad input (2). A bag cut off mid-write is read up to its last complete
message, with a warning on standard error.
"""

from __future__ import annotations

import csv
import io
import math
import os
import sys

from . import common
from ..parameters import MODEL_SPECS, preset as make_preset, PRESETS

__all__ = ['node_values', 'register', 'read_params_file', 'replay']

_TYPES = ('Odometry', 'TwistStamped', 'Float64')
_NODE = 'escooter_stability'


def register(sub, shared) -> None:
    """Add the ``replay`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser('replay', parents=[shared],
                       help='judge a recorded ride (rosbag2, MCAP or sqlite3) offline, '
                       'as the node would')
    p.add_argument('bag', metavar='BAG', help='rosbag2 directory or .mcap file')
    p.add_argument('--topic', help='speed topic (default: the only one of a speed type)')
    p.add_argument('--type', choices=_TYPES, help='speed message type (default: the '
                   "topic's)")
    p.add_argument('--params-file', metavar='YAML', help="the node's parameter file "
                   '(ros__parameters of escooter_stability)')
    p.add_argument('--out', metavar='FILE', help='timeline to FILE.csv or FILE.parquet '
                   '(- for CSV on standard output)')
    p.add_argument('--plot', metavar='PNG', help='speed over time with the self-stable '
                   'band and the unstable stretches, and the margin')
    p.add_argument('--format', choices=('text', 'json'), default='text')
    p.set_defaults(func=cmd_replay)


# -- parameters ---------------------------------------------------------------------------
def _flatten(tree, prefix=''):
    out = {}
    for key, value in tree.items():
        name = f'{prefix}{key}'
        if isinstance(value, dict):
            out.update(_flatten(value, name + '.'))
        else:
            out[name] = value
    return out


def read_params_file(path: str) -> dict:
    """Return {name: value} of the node's ``ros__parameters`` in the YAML file ``path``."""
    import yaml
    try:
        with open(path, encoding='utf-8') as f:
            doc = yaml.safe_load(f)
    except OSError as exc:
        raise common.InputError(f'--params-file {path}: {exc.strerror or exc}') from None
    except yaml.YAMLError as exc:
        raise common.InputError(f'--params-file {path}: not YAML ('
                                f'{" ".join(str(exc).split())})') from None
    if not isinstance(doc, dict):
        raise common.InputError(f'--params-file {path}: expected node: ros__parameters: ...')
    for key in (_NODE, '/' + _NODE, '/**'):
        section = doc.get(key)
        if isinstance(section, dict) and isinstance(section.get('ros__parameters'), dict):
            return _flatten(section['ros__parameters'])
    raise common.InputError(f'--params-file {path}: no ros__parameters for {_NODE} '
                            "(nor for '/**')")


def node_values(args) -> dict:
    """
    Return {name: value} of every node parameter: preset, file, then ``--set``.

    :raises InputError: an unknown parameter or preset, a file that cannot be read.
    """
    from ..ros.core import stability_config as nc
    own = {s.name: s for s in nc.ANALYSIS_SPECS + nc.TURNING_SPECS}
    model_names = {s.name for s in MODEL_SPECS}
    given = read_params_file(args.params_file) if args.params_file else {}
    name = given.pop(nc.PRESET, args.preset)
    if name not in PRESETS:
        raise common.InputError(f'unknown preset {name!r}; known: {", ".join(PRESETS)}')
    values = {nc.PRESET: name, **make_preset(name).as_dict(),
              **{n: s.default for n, s in own.items()}}
    for key, value in given.items():
        if key not in own and key not in model_names:
            common.check_name(key)  # says 'did you mean'
        values[key] = value
    changes = common.parse_assignments(args.set)
    node_changes = {k: v for k, v in changes.items() if k in own}
    model_changes = {k: v for k, v in changes.items() if k not in own}
    if model_changes:
        base = make_preset(name).updated({n: values[n] for n in model_names})
        values.update(common.with_components(base, model_changes))
    for key, value in node_changes.items():
        values[key] = (value if own[key].kind != 'string' or isinstance(value, str)
                       else str(value))
    return values


# -- the replay ---------------------------------------------------------------------------
def replay(bag, values, progress=None):
    """
    Return (rows, the RideJudge) of the speed topic of ``bag`` (a ``SpeedBag``).

    :param progress: ``progress(done, total)``, called every few hundred messages.
    """
    from ..ros.core.replay import RideJudge
    judge = RideJudge(values, bag.type_name)
    rows, first, total = [], None, bag.count or 0
    every = 500
    for k, (stamp, msg) in enumerate(bag.messages()):
        if first is None:
            first = stamp
        rows.append(judge.judge((stamp - first) / 1e9, msg))
        if progress is not None and k % every == 0:
            progress(k, max(total, k + 1))
    if progress is not None and total:
        progress(total, total)
    return rows, judge


def _column_names():
    from ..ros.core.replay import COLUMNS
    return [name for name, _ in COLUMNS], dict(COLUMNS)


def _csv(rows) -> str:
    names, units = _column_names()
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator='\n')
    w.writerow([f'{n} [{units[n]}]' if units[n] != '-' else n for n in names])
    for row in rows:
        w.writerow([repr(x) if isinstance(x, float) else x for x in row])
    return buf.getvalue()


def _parquet(rows, path):
    import pandas as pd
    names, _ = _column_names()
    frame = pd.DataFrame.from_records(rows, columns=names)
    try:
        frame.to_parquet(path, index=False)
    except OSError as exc:
        raise common.RunError(f'cannot write {path}: {exc.strerror or exc}') from None


def _null(x):
    return None if isinstance(x, float) and not math.isfinite(x) else x


def cmd_replay(args) -> int:
    """Replay the bag; write the timeline, the summary and the plot."""
    from ..ros.core import bags
    from ..ros.core.replay import summary
    if args.out and args.out != '-' and \
            os.path.splitext(args.out)[1].lower() not in ('.csv', '.parquet'):
        raise common.InputError(f'--out {args.out}: name the file .csv or .parquet '
                                '(- for CSV on standard output)')
    values = node_values(args)
    try:
        bag = bags.open_speed_bag(args.bag, args.topic, args.type)
        if bag.warning:
            print(f'{common.PROG}: warning: {bag.warning}', file=sys.stderr)
        progress = common.Progress(f'replay {bag.topic}', args.quiet)
        rows, judge = replay(bag, values, progress)
    except bags.BagError as exc:
        raise common.InputError(str(exc)) from None
    if not rows:
        raise common.InputError(f'{args.bag}: no message on {bag.topic}')
    result = summary(rows, judge.analysis.ranges)
    if args.out == '-':
        sys.stdout.write(_csv(rows))
    elif args.out and args.out.lower().endswith('.parquet'):
        _parquet(rows, args.out)
    elif args.out:
        common.write(args.out, _csv(rows))
    if args.plot:
        from ..plotting.replay import plot_replay
        common.plot(plot_replay, rows, judge.analysis.ranges, args.plot,
                    title=f'{os.path.basename(os.path.normpath(args.bag))}: {bag.topic} '
                    f'({values["preset"]})')
    names, units = _column_names()
    if args.format == 'json':
        doc = {'bag': os.fspath(args.bag), 'topic': bag.topic, 'type': bag.type_name,
               'warning': bag.warning, 'summary': result,
               'timeline': {n: [_null(r[i]) for r in rows] for i, n in enumerate(names)},
               'units': {n: u for n, u in units.items() if u != '-'}}
        sys.stdout.write(common.to_json(doc))
    elif args.out != '-':
        print(_text(bag, result))
    return 0


def _text(bag, s) -> str:
    from ..ros.core.status import format_ranges
    lines = [f'{bag.path}: {s["messages"]} messages on {bag.topic} ({bag.type_name}), '
             f'{s["duration"]:.3f} s',
             f'  self-stable speed ranges: {format_ranges(s["stable_speed_ranges"])}',
             f'  answered {s["answered"]} ({s["stable"]} self-stable, {s["unstable"]} not), '
             f'dropped {s["dropped"]}']
    if s['speed_min'] is not None:
        lines.append(f'  speed {s["speed_min"]:.4f} to {s["speed_max"]:.4f} m/s')
    lines.append(f'  time outside the self-stable range: {s["time_unstable"]:.3f} s '
                 f'({100 * s["fraction_unstable"]:.1f} %)')
    longest = s['longest_unstable']
    lines.append('  longest such stretch: ' + (
        'none' if longest is None else
        f'{longest["duration"]:.3f} s (from {longest["start"]:.3f} s to '
        f'{longest["end"]:.3f} s)'))
    return '\n'.join(lines)
