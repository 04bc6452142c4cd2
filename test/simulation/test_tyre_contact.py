"""
The tyres in the nonlinear simulator (simulation/tyre_contact.py, issue 21).

References: the linear analysis with tyres (J(v) of model/linear_tyres.py, itself
checked against the independent oracle test/support/tyre_oracle.py to 1e-10) for small
motions; the energy balance of the equations of motion; the magic formula's bound
mu F_z (closed form) for large slip.
"""

from escooter_stability.model import LinearizedModel
from escooter_stability.parameters import preset
from escooter_stability.simulation import simulate_nonlinear, Simulator
from escooter_stability.simulation.equations import NonlinearEquations
import numpy as np
import pytest
from scipy.linalg import eig, expm

ALPHA = {'handlebar.inertia_scale': 0.1}
TORUS = {'rear_wheel.torus_aspect_ratio': 0.3, 'front_wheel.torus_aspect_ratio': 0.3,
         'rear_wheel.ellipse_aspect_ratio': 1.0, 'front_wheel.ellipse_aspect_ratio': 1.0}
VEHICLES = {
    'bicycle': ('meijaard2007-bicycle', {}, 5.0),
    'es2-hoop-rigid': ('seat-exs-es2', ALPHA, 6.0),
    'es2-torus-suspended': ('seat-exs-es2-full', dict(ALPHA, **TORUS), 6.0),
}
LATERAL = ('phi_b', 'delta', 'psi_b', 'omega_phi', 'omega_delta', 'w_yb', 'omega_psi',
           'F_yR', 'F_yF')


def _vehicle(name, tyres='linear', **changes):
    base, extra, speed = VEHICLES[name]
    return preset(base).updated({**extra, 'tyres.model': tyres, **changes}), speed


def _linear_state(response, i, states, speed):
    """Return the simulator's sample i as the linear model's state (w_yb = y_b' - v psi)."""
    s = response.states
    return np.array([s['v_yb'][i] - speed * s['psi_b'][i] if n == 'w_yb' else s[n][i]
                     for n in states])


def _gap(p, speed, kick, duration=1.0):
    """
    Largest |x_nonlinear - expm(J t) x0| over the samples, relative to the state's scale.

    Each lateral state's scale is the largest |expm(J t) x0| of it over the samples: the
    forces (N) and the angles (rad) are compared on their own scales.
    """
    model = LinearizedModel(p)
    J = model.jacobian(speed)
    x0 = np.zeros(len(model.states))
    x0[model.states.index('omega_phi')] = kick
    # DOP853 at tolerances below the default: a 1e-4 kick must not meet the integration
    # error (LSODA, the default with tyres, controls it less tightly: a 3e-8 floor).
    r = simulate_nonlinear(p, speed, duration=duration, dt=duration / 4,
                           initial={'omega_phi': kick}, engine='scipy', method='DOP853',
                           rtol=1e-12, atol=1e-12)
    assert r.fall is None
    lateral = [model.states.index(n) for n in LATERAL if n in model.states]
    linear = np.array([(expm(J * t) @ x0)[lateral] for t in r.time])
    nonlinear = np.array([_linear_state(r, i, model.states, speed)[lateral]
                          for i in range(len(r.time))])
    scale = np.max(np.abs(linear), axis=0)
    return float(np.max(np.abs(nonlinear - linear) / scale))


@pytest.mark.parametrize('vehicle', sorted(VEHICLES))
def test_a_small_motion_follows_the_linear_tyre_model(vehicle):
    # The simulator's geometry (heading lines, camber, slip of the material point) is
    # exact; linearized it must be J(v) of the linear analysis, with a second-order gap.
    p, speed = _vehicle(vehicle)
    large, small = _gap(p, speed, 1e-3), _gap(p, speed, 1e-4)
    assert small < 1e-5
    assert large / small > 30.0  # second order: the gap is the nonlinearity, no error


def test_the_magic_formula_kick_decays_at_the_linear_eigenvalues():
    # A small kick with the magic formula: each lateral mode's coordinate (the left
    # eigenvectors of J(v) applied to the state) evolves as exp(lambda t) with the
    # eigenvalue of the linear tyre (the formula's slope at zero slip), within 1 %.
    p, speed = _vehicle('es2-hoop-rigid', 'magic-formula')
    model = LinearizedModel(p)
    J = model.jacobian(speed)
    values, left = eig(J, left=True, right=False)
    r = simulate_nonlinear(p, speed, duration=0.006, dt=0.002,  # |Im lambda| dt < pi
                           initial={'omega_phi': 1e-4, 'omega_delta': 1e-4},
                           engine='scipy')
    x = [_linear_state(r, i, model.states, speed) for i in range(len(r.time))]
    checked = 0
    for k, value in enumerate(values):
        if abs(value) < 1e-6:  # the trivial (cyclic) states
            continue
        c = [left[:, k].conj() @ xi for xi in x]
        if abs(c[0]) < 1e-9:
            continue
        rate = np.log(c[1] / c[0]) / (r.time[1] - r.time[0])
        assert abs(rate - value) <= 0.01 * abs(value), (value, rate)
        checked += 1
    assert checked >= 6


def test_the_magic_formula_saturates_in_a_large_slip():
    # A hard steer kick: the linear tyre's force grows past mu F_z, the magic formula's
    # stays below it (|F_y| <= mu F_z, the peak D of the formula).
    mu = 0.3
    runs = {}
    for tyres in ('linear', 'magic-formula'):
        friction = {'rear_tyre.peak_friction': mu, 'front_tyre.peak_friction': mu}
        p, speed = _vehicle('es2-hoop-rigid', tyres, **friction)
        eq = NonlinearEquations(p)
        r = simulate_nonlinear(p, speed, duration=0.3, dt=0.005,
                               initial={'omega_delta': 8.0}, engine='scipy')
        loads = eq.tyres.normal_loads
        runs[tyres] = max(np.max(np.abs(r.tyres[f'{w}_lateral_force'])) / f_z
                          for w, f_z in zip(('rear', 'front'), loads))
    assert runs['linear'] > 1.5 * mu
    assert runs['magic-formula'] <= mu * (1 + 1e-12)


def test_a_tyre_dissipates_energy():
    # sigma = 0, no camber force, no aligning moment, no suspension: the only
    # non-conservative force is F_y = -F_z C_alpha alpha at the slip velocity v_y, whose
    # power -F_z C_alpha alpha v_y <= 0.  The energy falls at every sample, and by the
    # integral of the tyres' power.
    zero = {f'{w}_tyre.{n}': 0.0 for w in ('rear', 'front')
            for n in ('relaxation_length', 'camber_coefficient', 'pneumatic_trail')}
    p, speed = _vehicle('es2-hoop-rigid', **zero)
    sim = Simulator(p, speed, initial={'omega_phi': 0.3, 'omega_delta': 0.5})
    energy, power, times = [], [], []
    while sim.t < 1.0:
        t_old, dense = sim.step()
        for t in np.linspace(t_old, sim.t, 5)[1:]:
            out = sim.outputs(t, dense(t))
            kin, force = sim.eq.tyre_forces(out['q'], out['u'])[:2]
            energy.append(out['energy'])
            power.append(sim.eq.tyres.power(kin, force, out['u']))
            times.append(t)
    energy, power = np.array(energy), np.array(power)
    assert np.all(np.diff(energy) < 0.0)
    assert np.all(power <= 0.0)
    # E(t) - E(t_0) = int P dt (trapezoid over the samples; its error is the bound).
    dissipated = np.concatenate([[0.0], np.cumsum(np.diff(times) * (power[1:] + power[:-1])
                                                  / 2)])
    assert np.max(np.abs(energy - energy[0] - dissipated)) < 1e-3 * abs(dissipated[-1])


def test_the_compiled_engine_refuses_tyres():
    p, speed = _vehicle('es2-hoop-rigid')
    with pytest.raises(ValueError, match='tyres.model linear runs on the scipy engine'):
        simulate_nonlinear(p, speed, duration=0.1, dt=0.05, engine='compiled')


def test_the_tyre_states_and_their_names():
    p, speed = _vehicle('es2-hoop-rigid', **{'rear_tyre.relaxation_length': 0.0})
    sim = Simulator(p, speed, initial={'F_yF': 5.0, 'v_yb': 0.01})
    assert sim.states[-1] == 'F_yF' and 'F_yR' not in sim.states
    assert sim.tyre_states.tolist() == [5.0]
    r = simulate_nonlinear(p, speed, duration=0.02, dt=0.01, initial={'F_yF': 5.0},
                           engine='scipy')
    assert r.states['F_yF'][0] == 5.0
    assert r.tyres['front_lateral_force'][0] == 5.0
