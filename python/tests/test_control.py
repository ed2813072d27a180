"""The observer and controllers stepped from Python, against closed-form values and a synthetic
ramp fault."""

import math

import numpy as np
import pytest

import supertwist

M, G = 0.80, 9.81


def test_observer_converges_on_a_ramp_loss():
    # A level vehicle moving only vertically, no aerodynamics (c_lift = c_drag = 0 in both the
    # "truth" and the observer). The loss ramps 0 -> 0.8 N over 2 s (0.4 N/s < f1_bar = 0.75 N/s
    # of the paper's gains) from t = 2 s and then holds; thrust is a damper that ignores it.
    obs = supertwist.ThrustLossObserver(mass=M, c_lift=0.0, c_drag=0.0)
    dt, sub = 0.005, 20
    vz, f_th = 0.0, M * G
    t_end, errors, converged_at = 12.0, [], None

    def loss(t):
        return 0.8 * min(max((t - 2.0) / 2.0, 0.0), 1.0)

    for k in range(int(t_end / dt)):
        t = k * dt
        assert obs.update([0.0, 0.0, vz], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], f_th, dt)
        err = obs.f_loss_hat - loss(t)
        if t > 4.0:
            errors.append(err)
            if converged_at is None and abs(err) < 0.04:
                converged_at = t
        f_th = M * G - 2.0 * M * vz  # commanded for the next interval
        h = dt / sub
        for i in range(sub):  # fine Euler of M dv/dt = f_th - f_loss - M g
            vz += h * ((f_th - loss(t + i * h)) / M - G)
    assert converged_at is not None and converged_at < 5.5, converged_at
    tail = np.abs(np.array(errors[-600:]))  # last 3 s
    assert tail.max() < 0.02 * 0.8
    assert obs.v1 == pytest.approx(obs.f_loss_hat - obs.alpha * math.copysign(math.sqrt(abs(obs.e_v)), obs.e_v))


def test_adaptive_observer_design_and_parameters():
    paper = supertwist.ThrustLossObserver()
    assert paper.design == "paper" and paper.gain_L == 0.0
    obs = supertwist.ThrustLossObserver(
        mass=M, c_lift=0.0, c_drag=0.0, design="adaptive",
        adaptive={"gain_max": 50.0, "implicit": True, "motor_lag": False})
    assert obs.design == "adaptive"
    assert obs.adaptive["gain_max"] == 50.0 and obs.adaptive["motor_lag"] is False
    assert obs.adaptive["implicit"] is True and obs.adaptive["gain_min"] == 0.3
    # A 2 N loss from the start, level and still: the adaptive gains catch it in well under
    # a second (the paper's beta = 0.825 N/s needs 2.4 s at least).
    vz, dt = 0.0, 0.005
    f_th = M * G + 2.0
    caught = None
    for k in range(400):
        assert obs.update([0.0, 0.0, vz], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], f_th, dt,
                          sample_age=0.0, fresh=True)
        if caught is None and abs(obs.f_loss_hat - 2.0) < 0.1:
            caught = k * dt
        assert obs.gain_L >= 0.3
        vz += dt * ((f_th - 2.0) / M - G)
    assert caught is not None and caught < 0.3, caught
    assert obs.f_loss_hat == pytest.approx(2.0, abs=0.02)
    # The estimate is the refinement's (the pair's v1 beside it), and it is what is compensated.
    assert obs.adaptive["refine"] is True and obs.compensated == obs.f_loss_hat
    assert obs.v1 == pytest.approx(2.0, abs=0.05)
    pair = supertwist.ThrustLossObserver(mass=M, c_lift=0.0, c_drag=0.0, design="adaptive",
                                         adaptive={"refine": False})
    assert pair.update([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], M * G, dt)
    assert pair.update([0.0, 0.0, -0.01], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], M * G, dt)
    assert pair.f_loss_hat == pair.v1 == pair.compensated  # without it, the integral part
    assert paper.compensated == paper.v1
    with pytest.raises(ValueError, match="design"):
        supertwist.ThrustLossObserver(design="fancy")
    with pytest.raises(ValueError, match="unknown key 'gain_maxx'"):
        supertwist.ThrustLossObserver(design="adaptive", adaptive={"gain_maxx": 1.0})
    with pytest.raises(ValueError, match="belongs to design='adaptive'"):
        supertwist.ThrustLossObserver(adaptive={"gain_max": 1.0})
    with pytest.raises(ValueError, match="observer.gain_max"):
        supertwist.ThrustLossObserver(design="adaptive", adaptive={"gain_min": 9.0, "gain_max": 5.0})


def test_observer_rejects_non_finite_input_and_keeps_state():
    obs = supertwist.ThrustLossObserver()
    assert obs.update([0, 0, 0.1], [0, 0, 0], [0, 0, 0], M * G)
    before = (obs.f_loss_hat, obs.e_v, obs.v1)
    assert not obs.update([0, 0, float("nan")], [0, 0, 0], [0, 0, 0], M * G)
    assert not obs.update([0, 0, 0], [0, 0, 0], [0, 0, 0], M * G, dt=0.0)
    assert (obs.f_loss_hat, obs.e_v, obs.v1) == before


def test_observer_parameters_are_checked_and_remark1():
    with pytest.raises(ValueError, match="alpha"):
        supertwist.ThrustLossObserver(alpha=-1.0)
    alpha, beta = supertwist.ThrustLossObserver.gains_from_fault_rate_bound(0.75)
    assert alpha == pytest.approx(1.5 * math.sqrt(0.75)) and beta == pytest.approx(0.825)
    assert supertwist.ThrustLossObserver().alpha == 1.30


def test_position_controller_hover_and_compensation_closed_form():
    c = supertwist.PositionController(mass=M)
    x = np.array([0.0, 0.0, 1.5])
    assert c.update(x, [0, 0, 0], [0, 0, 0], x_d=x)
    # On the reference at rest: u = [0, 0, g + (D_z + L_z)/M] = [0, 0, g], so f_th = M g, level.
    assert c.f_th == pytest.approx(M * G, rel=1e-12)
    np.testing.assert_allclose(c.euler_d, [0, 0, 0], atol=1e-12)
    c.reset()
    # Compensation adds the observer's v1 = f̂_loss - alpha sig(e_v) to the thrust (13a).
    assert c.update(x, [0, 0, 0], [0, 0, 0], x_d=x, v1=0.5, compensation=True)
    assert c.f_th == pytest.approx(M * G + 0.5, rel=1e-12)
    c.reset()
    assert c.update(x, [0, 0, 0], [0, 0, 0], x_d=x, v1=0.5, compensation=False)
    assert c.f_th == pytest.approx(M * G, rel=1e-12)
    assert not c.update([float("inf"), 0, 0], [0, 0, 0], [0, 0, 0], x_d=x)
    with pytest.raises(ValueError, match="lambda"):
        supertwist.PositionController(lambda_=[4.0, -1.0, 4.0])


def test_fault_tolerant_controller_from_a_scenario(short_additive):
    ftc = supertwist.controller_for(short_additive)
    x = [0.0, 0.0, 1.5]
    assert ftc.update(x, [0, 0, 0], [0, 0, 0], [0, 0, 0], x_d=x)
    assert ftc.f_th == pytest.approx(M * G, rel=1e-12)
    hover = M * G / 28.0  # the assumed vehicle's hover thrust (docs/design.md)
    assert ftc.thrust_norm == pytest.approx(ftc.f_th * hover / (M * G), rel=1e-12)
    assert ftc.f_loss_hat == 0.0 and ftc.compensation
