"""The IDRNN's structure: its signature, its typed configuration and presets, output() the very
action of step(), motor learning's result type."""

import dataclasses
import inspect
import math

import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl.controllers.idrnn import (
    IDRNN,
    PRESETS,
    IDRNNConfig,
    MotorStatus,
    field_names,
)
from ideomotor_ctrl.controllers.idrnn.tick import plan

SINE = ic.targets.sine(period=100)

#: The three forms on a plant each suits: Algorithm 2, Algorithm 3, Algorithm 2 through a dead
#: time; a short warm-up so that both babbling and motor learning are covered.
FORMS = {
    "algorithm-2": ("rnn-converging", {"warmup": 100}),
    "algorithm-3": ("linear-oscillator", {"delay": 20, "warmup": 100}),
    "dead-time": ("rnn-delayed", {"warmup": 100}),
    "algorithm-2-rate-limited": ("rnn-oscillatory", {"warmup": 100, "du_max": 0.05}),
    "algorithm-2-widening": ("rnn-diverging", {"warmup": 50, "u_start": 0.02, "widen_after": 5,
                                               "u_min": -50.0, "u_max": 50.0}),
}


def test_the_signature_lists_every_parameter():
    listed = inspect.signature(IDRNN).parameters
    assert set(field_names()) <= set(listed)
    assert {"preset", "seed"} <= set(listed)
    assert all(p.kind is inspect.Parameter.KEYWORD_ONLY for p in listed.values())
    assert not any(p.kind is inspect.Parameter.VAR_KEYWORD for p in listed.values())


@pytest.mark.parametrize(("name", "value"), [
    ("symmetrize", "False"), ("p_reset", 1), ("learn", "yes"), ("n_r", 10.0), ("warmup", True),
    ("delay", "20"), ("alpha", "0.5"), ("sigma", True), ("regularizer", 1),
    ("controlled", [0.0]), ("controlled", "0"), ("u_min", "low"), ("du_max", [None]),
])
def test_wrong_types_raise_type_errors_naming_the_parameter(name, value):
    with pytest.raises(TypeError, match=rf"^{name}="):
        IDRNN(**{name: value})
    with pytest.raises(TypeError, match=rf"^{name}="):
        IDRNNConfig(**{name: value})


@pytest.mark.parametrize(("name", "value", "allowed"), [
    ("lambda_a", 0.0, r"allowed \(0.0, 1.0\]"), ("babble_coefficient", 1.0, r"\[0.0, 1.0\)"),
    ("n_r", 0, r"integers in \[1, inf\]"), ("u_start", -1.0, "> 0"),
    ("motor_target", "as-printed", "'derivation', 'printed'"), ("n_u", 0, r"\[1, inf\]"),
])
def test_bad_values_name_the_parameter_the_value_and_what_is_allowed(name, value, allowed):
    with pytest.raises(ValueError, match=rf"^{name}={value!r}.*{allowed}"):
        IDRNNConfig(**{name: value})


def test_limits_take_one_value_or_one_per_action():
    assert IDRNNConfig(n_u=2, u_max=(1.0, 2.0)).u_max == (1.0, 2.0)
    assert IDRNN(seed=0, n_u=2, u_max=np.array([1.0, 2.0]), u_start=math.inf).action_range[
        1].tolist() == [1.0, 2.0]
    with pytest.raises(ValueError, match=r"u_max=.*has 3 entries: allowed 1 or n_u=2"):
        IDRNNConfig(n_u=2, u_max=(1.0, 2.0, 3.0))


def test_presets_are_config_values_and_resolve_by_algorithm():
    assert all(isinstance(cfg, IDRNNConfig) for cfg in PRESETS.values())
    assert PRESETS["default"] == IDRNNConfig()
    with pytest.raises(dataclasses.FrozenInstanceError):
        PRESETS["default"].n_r = 10
    resolved = {a: cfg.resolved() for a, cfg in (
        ("instantaneous", IDRNNConfig()), ("delayed", IDRNNConfig(delay=20)),
        ("dead-time", IDRNNConfig(dead_time=50)))}
    for algorithm, cfg in resolved.items():
        assert cfg.algorithm == algorithm
        assert None not in dataclasses.astuple(cfg)[:1] + tuple(
            getattr(cfg, k) for k in ("sigma", "kappa", "gamma", "tau", "alpha", "lambda_p",
                                      "lambda_f", "mu_f", "preview"))
    assert (resolved["instantaneous"].tau, resolved["delayed"].tau) == (0.15, 0.1)
    assert resolved["dead-time"].preview == 50 and resolved["delayed"].preview == 20
    assert resolved["delayed"].future_moves and resolved["delayed"].lambda_p == 0.99
    assert resolved["delayed"].lambda_f == 0.997  # future_moves' (move_plan.forgetting)
    literal = PRESETS["paper-literal"].replace(delay=20).resolved()
    assert literal.preview == 0 and literal.mu_f == literal.mu_p == 1e-6
    assert IDRNN(seed=0, preset="paper-literal").config == PRESETS["paper-literal"].resolved()


def test_resolve_gives_for_plant_s_parameters_without_drawing_weights():
    for name, kw in [("rnn-delayed", {}), ("heating-tank", {"delay": 20}),
                     ("rnn-converging", {"preset": "paper-literal"})]:
        plant = ic.plants.make(name, seed=0)
        assert IDRNN.resolve(kw, plant=plant) == IDRNN.for_plant(plant, seed=0, **kw).params
    assert IDRNN.resolve({"delay": 5}) == IDRNN(delay=5, seed=0).params
    assert IDRNN.resolve({}, plant=ic.plants.make("rnn-delayed"))["dead_time"] == 50


class OutputThenStep:
    """Drives ``ctrl`` as simulate does, asking ``output`` before each ``step``: output must
    leave the state as it was and return exactly the action step then returns, read from the
    very motor weights step then stores."""

    def __init__(self, ctrl):
        self.ctrl, self.preview, self.ticks = ctrl, ctrl.preview, 0

    def step(self, y, r):
        before = self.ctrl.get_state()
        u_output = self.ctrl.output(y, r)
        planned = plan(self.ctrl, np.asarray(y, float), np.asarray(r, float))
        assert np.array_equal(before, self.ctrl.get_state())
        u = self.ctrl.step(y, r)
        assert np.array_equal(u_output, u), (self.ticks, u_output - u)
        # the motor weights the action was read from are those the RLS step wrote
        assert np.array_equal(planned.motor.W_ar, self.ctrl.state.W_ar)
        self.ticks += 1
        return u


@pytest.mark.parametrize("form", FORMS)
def test_output_is_the_action_of_step_bit_for_bit(form):
    """Over the warm-up and motor learning, in closed loop."""
    name, kw = FORMS[form]
    ctrl = IDRNN.for_plant(ic.plants.make(name, seed=1), seed=1, **kw)
    run = ic.simulate(ic.plants.make(name, seed=1), OutputThenStep(ctrl), SINE, steps=300)
    assert run.status == "finished", run.message
    assert ctrl.tick == 300 and np.isfinite(ctrl.get_state()).all()
    if form.endswith("widening"):
        assert ctrl.action_range[1][0] > 0.02  # the range widened on the way


@pytest.mark.parametrize("form", FORMS)
def test_a_config_round_trip_gives_the_same_run(form):
    name, kw = FORMS[form]
    plant = ic.plants.make(name, seed=2)
    ctrl = IDRNN.for_plant(plant, seed=3, **kw)
    twin = IDRNN.from_config(ctrl.config, seed=3)
    assert twin.config == ctrl.config and twin.params == ctrl.params
    runs = [ic.simulate(plant, c, SINE, steps=200) for c in (ctrl, twin)]
    assert np.array_equal(runs[0].u, runs[1].u) and np.array_equal(runs[0].y, runs[1].y)
    assert np.array_equal(ctrl.get_state(), twin.get_state())
    with pytest.raises(TypeError, match="config="):
        IDRNN.from_config(ctrl.params)


def test_motor_learning_says_what_it_does_on_a_tick():
    ctrl = IDRNN(seed=0, warmup=3, motor_from_perception=False)  # the reservoir-only step
    y, r = np.array([0.1]), np.array([0.2])
    statuses = []
    for _ in range(5):
        planned = plan(ctrl, y, r)
        statuses.append(planned.motor.status)
        ctrl.step(y, r)
        # the W_ar the plan's action was read from is the one rls_step then wrote
        assert np.array_equal(planned.motor.W_ar, ctrl.state.W_ar)
    assert statuses == [MotorStatus.OFF] * 3 + [MotorStatus.LEARN] * 2
    ctrl.state.P_a[...] = -100.0 * np.eye(ctrl.n_r)  # indefinite: the gain's denominator < 0
    planned = plan(ctrl, y, r)
    assert planned.motor.status is MotorStatus.RESET and planned.motor.target is None
    W_ar = ctrl.state.W_ar.copy()
    ctrl.step(y, r)
    assert ctrl.p_resets == 1 and np.array_equal(ctrl.state.P_a, np.eye(ctrl.n_r))
    assert np.array_equal(ctrl.state.W_ar, W_ar)  # no motor step on a reset
    assert np.isnan(ctrl.signals()["motor_target"]).all()


def test_line_8_gains_by_algorithm_and_horizon():
    # studies/control_tasks/line8_gains.md: Algorithm 2's innovation 1 where RLS tracks without
    # a dead time; Algorithm 3 at Algorithm 2's tau at short horizons only
    from ideomotor_ctrl.controllers.idrnn.defaults import SHORT_HORIZON

    def gains(**kw):
        cfg = IDRNNConfig(**kw).resolved()
        return cfg.tau, cfg.innovation
    assert gains() == (0.15, 1.0)
    assert gains(dead_time=50) == (0.15, 0.5)
    assert gains(learning="lms") == gains(motor_goal="reward") == (0.15, 0.5)
    # Algorithm 3 reads future_innovation, not innovation: 0
    assert gains(delay=5) == gains(delay=SHORT_HORIZON) == (0.15, 0.0)
    assert gains(delay=SHORT_HORIZON + 1) == gains(delay=20, learning="lms") == (0.1, 0.0)
    # given values win (innovation where it is read: Algorithm 3 refuses it, config's check)
    assert gains(delay=5, tau=0.1) == (0.1, 0.0) and gains(tau=0.1, innovation=0.2) == (0.1, 0.2)
    with pytest.raises(ValueError, match="innovation=0.2 is read by Algorithm 2 only"):
        IDRNNConfig(delay=5, innovation=0.2)
    assert PRESETS["paper-literal"].replace(delay=5).resolved().tau == 0.1
    assert PRESETS["paper-literal"].resolved().innovation == 0.0
