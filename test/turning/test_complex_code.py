"""turning/complex_code.py: the simulator's generated code, complex-safe."""

from escooter_stability.parameters import preset
from escooter_stability.simulation import _generated as real
from escooter_stability.turning import complex_code as cplx
from escooter_stability.turning.equations import TurnEquations
import numpy as np
import pytest
from support.fresh_interpreter import loaded_modules


@pytest.mark.parametrize('name', ['seat-exs-es2-full', 'meijaard2007-bicycle'])
def test_complex_code_equals_the_real_code_and_differentiates_exactly(name):
    te = TurnEquations(preset(name))
    tag = 'rigid' if te.eq.rigid else 'suspended'
    rng = np.random.default_rng(1)
    q = te.reference_coordinates + 0.1 * rng.standard_normal(te.eq.n)
    u = rng.standard_normal(te.eq.n)
    for kind, args in (('holonomic', (q,)), ('dynamics', (q, u)), ('outputs', (q,))):
        f_r, f_c = getattr(real, f'{kind}_{tag}'), getattr(cplx, f'{kind}_{tag}')
        for a, b in zip(f_r(*args, te.eq.p, te.eq.sigma), f_c(*args, te.eq.p, te.eq.sigma)):
            np.testing.assert_allclose(b.real, a, rtol=1e-14, atol=1e-14)
    # d C / dq by the complex step equals the generated C_x.
    C_x = real.__dict__[f'holonomic_{tag}'](q, te.eq.p, te.eq.sigma)[1]
    h = 1e-30
    for j in range(te.eq.n):
        dq = q.astype(complex)
        dq[j] += 1j * h
        column = cplx.__dict__[f'holonomic_{tag}'](dq, te.eq.p, te.eq.sigma)[0][:, 0].imag / h
        np.testing.assert_allclose(column, C_x[:, j], rtol=1e-12, atol=1e-12)


def test_turns_do_not_import_sympy():
    code = ('from escooter_stability.parameters import preset; '
            'from escooter_stability.turning import steady_turn; '
            "steady_turn(preset('seat-exs-es2-full'), 5.0, 10.0)")
    assert 'sympy' not in loaded_modules(code)
