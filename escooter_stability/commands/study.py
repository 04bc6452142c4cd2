"""``escooter-stability study``: the paper's studies (Sect. 4) and the studies beyond it."""

from __future__ import annotations

import csv
import io
import sys
from typing import List

from . import rider_population, study_arms, study_tyres
from .common import (branch_labels, InputError, parse_assignments, parse_speeds, plot, Progress,
                     ranges_text, speed_step, SPEEDS_HELP, to_json, write)
from ..analysis import STUDIES
from ..parameters import preset

__all__ = ['register']


def _refuse_foreign_options(args) -> None:
    """Refuse an option that belongs to other studies than ``args.name``, naming them."""
    owners = {rider_population.NAME: rider_population.OPTIONS,
              **{name: study_arms.OPTIONS for name in study_arms.NAMES},
              study_tyres.NAME: study_tyres.OPTIONS}
    for option in sorted({o for options in owners.values() for o in options}):
        if option in owners.get(args.name, ()) or getattr(args, option, None) in (None, False):
            continue
        names = [n for n, options in owners.items() if option in options]
        listed = names[0] if len(names) == 1 else ', '.join(names[:-1]) + ' and ' + names[-1]
        studies = listed + (' studies' if len(names) > 1 else ' study')
        raise InputError(f'--{option.replace("_", "-")} is an option of the {studies} only')


def cmd_study(args) -> int:
    _refuse_foreign_options(args)
    if args.name == rider_population.NAME:  # a map, not sweeps: its own module
        return rider_population.cmd_study(args)
    if args.name in study_arms.NAMES:
        return study_arms.cmd_study(args)
    if args.name == study_tyres.NAME:
        return study_tyres.cmd_study(args)
    if args.name not in STUDIES:
        raise InputError(f"unknown study {args.name!r}; known: {', '.join(STUDIES)}, "
                         f"{rider_population.NAME}, {', '.join(study_arms.NAMES)}, "
                         f'{study_tyres.NAME}')
    speeds = parse_speeds(args.speeds)
    step = speed_step(args.speeds)
    changes = parse_assignments(args.set)
    preset(args.preset, **changes)  # validate before running
    progress = Progress(f'study {args.name}', args.quiet)
    study = STUDIES[args.name](speeds[0], speeds[-1], step, base_preset=args.preset,
                               base_changes=changes, progress=progress)
    if args.plot:
        from ..plotting.sweeps import plot_study
        plot(plot_study, study, args.plot)
    rows = study.summary()
    doc = {'study': study.name, 'title': study.title, 'figures': study.figures,
           'v_min': float(speeds[0]), 'v_max': float(speeds[-1]), 'step': step,
           'curves': rows, 'units': {'speed': 'm/s'}}
    if args.json:
        write(args.json, to_json(doc))
    if args.csv:
        write(args.csv, study_csv(study))
    if args.format == 'json':
        sys.stdout.write(to_json(doc))
        return 0
    print(f'{study.title} ({study.figures})')
    for row in rows:
        ranges = ranges_text(row['stable_ranges'])
        print(f'  {row["panel"]} | {row["label"]}: self-stable {ranges}')
    return 0


def study_csv(study) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator='\n')
    curves = [(p, c) for p in study.panels for c in p.curves]
    labels: List[str] = []
    for _, c in curves:
        sw = c.sweep
        for lab, t in zip(branch_labels(list(sw.modes), list(sw.trivial)), sw.trivial):
            if not t and lab not in labels:
                labels.append(lab)
    header = ['panel', 'scenario', 'speed [m/s]']
    for lab in labels:
        header += [f'{lab} Re [1/s]', f'{lab} Im [1/s]']
    w.writerow(header + ['margin [1/s]'])
    for panel, c in curves:
        sw = c.sweep
        col = {lab: j for j, lab in enumerate(branch_labels(list(sw.modes),
                                                            list(sw.trivial)))}
        for k, v in enumerate(sw.speeds):
            row = [panel.title, c.label, repr(float(v))]
            for lab in labels:
                if lab in col:
                    z = sw.eigenvalues[k, col[lab]]
                    row += [repr(float(z.real)), repr(float(z.imag))]
                else:
                    row += ['', '']
            w.writerow(row + [repr(float(sw.margin[k]))])
    return buf.getvalue()


def register(sub, shared) -> None:
    """Add the ``study`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser('study', parents=[shared], help="one of the paper's studies, "
                       'rider-population, arms, upper-body or tyres')
    p.add_argument('name', metavar='NAME',
                   help='one of: ' + ', '.join([*STUDIES, rider_population.NAME,
                                                *study_arms.NAMES, study_tyres.NAME]))
    p.add_argument('--speeds', default='0:10:0.01', help=SPEEDS_HELP)
    p.add_argument('--plot', metavar='PNG', help='write the figure to this PNG')
    p.add_argument('--csv', metavar='FILE', help='write every curve as CSV')
    p.add_argument('--json', metavar='FILE', help='write the stable ranges as JSON')
    p.add_argument('--format', choices=('text', 'json'), default='text')
    p.set_defaults(func=cmd_study)
