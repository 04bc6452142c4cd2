"""
The interactive page of an exploration run (``dashboard --explore DIR``), with bokeh.

The marginals (each varied quantity against a chosen result, one point per valid
sample) and the pairwise map of two chosen quantities coloured by that result, the
same views as :func:`~escooter_stability.plotting.exploration.plot_exploration` draws
to PNG, with the result and the pair picked in the page. bokeh is imported inside
:func:`explore_document`.
"""

from __future__ import annotations

__all__ = ['RESULTS', 'explore_document']

#: The result columns offered, the first shown first.
RESULTS = ('widest_width', 'self_stable', 'total_width', 'weave_speed', 'capsize_speed',
           'n_ranges')


def explore_document(doc, frame, names, title=''):
    """Fill the bokeh document ``doc`` with the page of ``frame`` over the axes ``names``."""
    from bokeh.layouts import column
    from bokeh.layouts import gridplot
    from bokeh.layouts import row
    from bokeh.models import ColorBar
    from bokeh.models import ColumnDataSource
    from bokeh.models import Div
    from bokeh.models import LinearColorMapper
    from bokeh.models import Select
    from bokeh.palettes import Viridis256
    from bokeh.plotting import figure

    valid = frame[frame['valid']] if len(frame) else frame
    results = [r for r in RESULTS if r in frame.columns]
    data = {name: valid[name].astype(float).tolist() for name in list(names) + results}
    data['value'] = list(data[results[0]]) if results else []
    source = ColumnDataSource(data, name='samples')
    mapper = LinearColorMapper(palette=Viridis256)

    def limits(values):
        finite = [v for v in values if v == v]
        return (min(finite), max(finite)) if finite else (0.0, 1.0)
    mapper.low, mapper.high = limits(data['value'])
    marginals = []
    for name in names:
        f = figure(width=300, height=240, x_axis_label=name, y_axis_label='result',
                   tools='pan,box_zoom,wheel_zoom,reset,hover', name='marginal:' + name)
        f.scatter(name, 'value', source=source, size=4, alpha=0.5,
                  color={'field': 'value', 'transform': mapper})
        marginals.append(f)
    pick = Select(title='result', value=results[0] if results else '', options=results,
                  name='result')
    x = Select(title='x', value=names[0], options=list(names), name='x')
    y = Select(title='y', value=names[1] if len(names) > 1 else names[0],
               options=list(names), name='y')
    data['px'], data['py'] = list(data[x.value]), list(data[y.value])
    source.data = data
    pair = figure(width=460, height=420, x_axis_label=x.value, y_axis_label=y.value,
                  title='pairwise map', tools='pan,box_zoom,wheel_zoom,reset,hover',
                  name='pairwise')
    pair.scatter('px', 'py', source=source, size=6,
                 color={'field': 'value', 'transform': mapper})
    pair.add_layout(ColorBar(color_mapper=mapper), 'right')

    def on_result(attr, old, new):
        values = list(source.data[new])
        mapper.low, mapper.high = limits(values)
        source.data = dict(source.data, value=values)

    def on_pair(attr, old, new):
        source.data = dict(source.data, px=list(source.data[x.value]),
                           py=list(source.data[y.value]))
        pair.xaxis.axis_label, pair.yaxis.axis_label = x.value, y.value

    pick.on_change('value', on_result)
    x.on_change('value', on_pair)
    y.on_change('value', on_pair)
    doc.title = title or 'exploration'
    doc.add_root(column(Div(text='<h2>%s</h2><p>%d valid samples of %d</p>' % (
        title or 'exploration', len(valid), len(frame))), row(pick, x, y),
        gridplot(marginals, ncols=4), pair))
