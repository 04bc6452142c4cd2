"""The paper's studies (analysis/studies.py) reproduce the ranges it reports."""

from escooter_stability.analysis import STUDIES
import numpy as np


def test_studies_reproduce_the_paper_ranges():
    # Paper Sect. 4: alpha = 0.5: 6.22-9.18 (closed form: 6.17, docs/model.md); alpha = 0.1:
    # 4.56-9.18; Alt rider alpha = 0.1: 4.53-9.18; every other scenario none.
    published = {('handlebar-inertia', 'alpha = 0.1'): (4.56, 9.18),
                 ('rider-inertia', 'Bm'): (4.56, 9.18),
                 ('rider-inertia', 'Alt'): (4.53, 9.18),
                 ('torus-aspect-ratio', 'hoop'): (4.53, 9.18)}
    assert set(STUDIES) == {'bicycle-vs-escooter', 'handlebar-inertia', 'rider-inertia',
                            'torus-aspect-ratio', 'ellipse-aspect-ratio',
                            'steer-axis-tilt', 'suspension'}
    checked = set()
    for name, func in STUDIES.items():
        study = func(0.0, 10.0, 0.05)
        assert study.panels
        for panel in study.panels:
            for curve in panel.curves:
                ranges = curve.result.stable_ranges
                if curve.label in ('bicycle', 'alpha = 0.5'):
                    assert len(ranges) == 1
                    continue
                key = (name, curve.label)
                alpha = curve.parameters.handlebar_inertia_scale
                if key in published and alpha == 0.1:
                    np.testing.assert_allclose(ranges, [published[key]], atol=0.01)
                    checked.add(key)
                else:
                    assert ranges == [], (name, panel.title, curve.label)
    assert checked == set(published)  # each published range was found and compared
