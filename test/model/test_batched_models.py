"""model/batched.py: stacked models equal LinearizedModel set by set."""

from escooter_stability.model import LinearizedModel, ModelError
from escooter_stability.model.batched import build_models
from escooter_stability.parameters import preset
import numpy as np


def test_stacked_jacobians_equal_the_one_set_model():
    rng = np.random.default_rng(5)
    sets = []
    for name in ('seat-exs-es2', 'seat-exs-es2-full', 'meijaard2007-bicycle'):
        for _ in range(8):
            sets.append(preset(name, **{
                'geometry.steer_axis_tilt': rng.uniform(0.1, 0.5),
                'handlebar.inertia_scale': rng.uniform(0.2, 2.0),
                'rear_suspension.stiffness': rng.uniform(30.0, 3000.0)}))
    sets.append(preset('seat-exs-es2', **{'suspension.enabled': True,
                                          'rear_suspension.stiffness': 10.0}))
    batches, errors = build_models(sets)
    assert len(batches) == 2 and len(errors) >= 1
    seen = set(errors)
    for batch in batches:
        for k, i in enumerate(batch.indices.tolist()):
            seen.add(i)
            model = LinearizedModel(sets[i])
            assert batch.states == model.states
            assert batch.lateral_indices == model.lateral_indices
            assert batch.suspension_indices == model.suspension_indices
            for mine, ref in ((batch.J0, model.J0), (batch.J1, model.J1),
                              (batch.J2, model.J2)):
                scale = max(1.0, float(np.max(np.abs(ref))))
                assert np.max(np.abs(mine[k] - ref)) <= 1e-12 * scale
    assert seen == set(range(len(sets)))
    for i, reason in errors.items():
        try:
            LinearizedModel(sets[i])
        except ModelError as exc:
            assert str(exc) == reason
        else:
            raise AssertionError(f'set {i} is valid for LinearizedModel')


def test_no_sets():
    assert build_models([]) == ([], {})


def test_stacked_least_squares_equal_lstsq_also_rank_deficient():
    from escooter_stability.model.batched import _least_squares
    rng = np.random.default_rng(8)
    A = rng.normal(size=(6, 13, 10))
    A[2, :, 9] = A[2, :, 0]  # rank 9: lstsq's minimum-norm solution
    b = rng.normal(size=(6, 13, 1))
    x = _least_squares(A, b)
    for k in range(6):
        want = np.linalg.lstsq(A[k], -b[k, :, 0], rcond=None)[0]
        np.testing.assert_allclose(x[k], want, rtol=1e-12, atol=1e-12)
