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
    # Only the last set (springs too soft to carry the rider) has no equilibrium.
    assert len(batches) == 2 and list(errors) == [len(sets) - 1]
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


def test_generated_terms_are_the_same_bits_for_arrays_and_floats():
    """The batched terms repeat the scalar ones' arithmetic exactly (no pow vs product)."""
    from escooter_stability.model import _generated as one, _generated_batched as many
    from escooter_stability.model import numeric_parameters
    rng = np.random.default_rng(9)
    sets = [preset(name, **{'geometry.steer_axis_tilt': rng.uniform(0.1, 0.5),
                            'handlebar.inertia_scale': rng.uniform(0.2, 2.0),
                            'front_wheel.torus_aspect_ratio': rng.uniform(0.0, 0.4),
                            'front_wheel.ellipse_aspect_ratio': rng.uniform(0.7, 1.3)})
            for name in ('seat-exs-es2', 'seat-exs-es2-full') for _ in range(150)]
    values = np.array([numeric_parameters(p) for p in sets]).T  # long: numpy's SIMD loops
    r = rng.uniform(-0.3, 0.3, (3, len(sets)))
    lam = rng.uniform(-500.0, 500.0, (6, len(sets)))
    v = 3.7
    calls = [(f'{kind}_terms_{case}', extra)
             for case in ('rigid', 'suspended')
             for kind, extra in (('constraint', ()), ('dynamic', (lam,)), ('input', ()))]

    def outputs(x):
        return x if isinstance(x, tuple) else (x,)
    for name, extra in calls:
        batched = outputs(getattr(many, name)(values, (r[0], r[1], r[2], v), *extra))
        for k in range(0, len(sets), 7):
            scalar = outputs(getattr(one, name)(
                tuple(values[:, k]), (r[0, k], r[1, k], r[2, k], v),
                *(tuple(x[:, k]) for x in extra)))
            for A, B in zip(batched, scalar):
                assert np.array_equal(np.broadcast_to(A, (len(sets),) + B.shape)[k], B), name
    batched = many.equilibrium_terms(values, r[:2])
    for k in range(0, len(sets), 7):
        for A, B in zip(batched, one.equilibrium_terms(tuple(values[:, k]), r[:2, k])):
            assert np.array_equal(np.broadcast_to(A, (len(sets),) + B.shape)[k], B)
