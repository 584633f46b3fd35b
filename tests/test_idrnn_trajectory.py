"""The reference trajectory of line 8 (``trajectory_pole``): an IDRNN with the pole ``a`` is,
bit for bit, the IDRNN without it shown ``r - a^h (r - y)`` (``h`` the horizon of its line 8),
the pole 0 is the IDRNN without the option (and leaves run keys alone), and bad values are
refused with the parameter named."""

import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl.controllers.idrnn import IDRNN
from ideomotor_ctrl.controllers.idrnn.steps import reference_trajectory

# surprise_ratio 0: the surprise judges the reference given, not the one the tick runs on, so
# a twin shown the trajectory would keep another in its state
SMALL = {"n_r": 20, "warmup": 5, "motor_from_goal": False, "surprise_ratio": 0.0}


def stimuli(ticks: int = 60, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.normal(0.0, 0.5, (ticks, 1)), rng.normal(0.0, 0.5, (ticks, 1))


@pytest.mark.parametrize("form, horizon", [({}, 1), ({"delay": 4}, 4),
                                           ({"dead_time": 3}, 4)])
def test_the_pole_is_the_idrnn_shown_the_trajectory(form, horizon):
    pole = 0.8
    off = {"integral_gain": 0.0}  # the twin is shown the trajectory alone
    shaped, plain = (IDRNN(seed=3, trajectory_pole=pole, **SMALL, **form, **off),
                     IDRNN(seed=3, **SMALL, **form, **off))
    for y, r in zip(*stimuli(), strict=True):
        shown = r - pole ** horizon * (r - y)
        assert np.array_equal(shaped.output(y, r), plain.output(y, shown))
        assert np.array_equal(shaped.step(y, r), plain.step(y, shown))
    assert np.array_equal(shaped.state.flat, plain.state.flat)


def test_reference_trajectory_moves_from_the_output_towards_the_reference():
    r, y = np.array([1.0, -2.0]), np.array([0.0, 0.0])
    assert np.array_equal(reference_trajectory(r, y, 0.0, 5), r)
    np.testing.assert_allclose(reference_trajectory(r, y, 0.5, 1), r / 2)
    np.testing.assert_allclose(reference_trajectory(r, y, 0.9, 10), (1 - 0.9 ** 10) * r)


def test_pole_zero_is_the_idrnn_without_it_and_keeps_run_keys():
    assert "trajectory_pole" not in ic.controllers.resolve("idrnn", {})
    assert "trajectory_pole" not in ic.controllers.resolve(
        "idrnn", {}, plant=ic.plants.make("fopdt"))
    assert ic.controllers.resolve("idrnn", {"trajectory_pole": 0.9})["trajectory_pole"] == 0.9
    a, b = IDRNN(seed=1, trajectory_pole=0.0), IDRNN(seed=1)
    for y, r in zip(*stimuli(), strict=True):
        assert np.array_equal(a.step(y, r), b.step(y, r))


def test_for_plant_aims_at_r_and_keeps_a_pole_given():
    # studies/control_tasks/reference_trajectory.md: with future_moves no pole is better on
    # the plant with an inverse response, where 0.9 was the default before
    plant = ic.plants.make("non-minimum-phase")
    assert "trajectory_pole" not in ic.controllers.resolve("idrnn", {}, plant=plant)
    given = ic.controllers.resolve("idrnn", {"trajectory_pole": 0.5}, plant=plant)
    assert given["trajectory_pole"] == 0.5
    assert "trajectory_pole" not in ic.controllers.resolve("idrnn", {"delay": 10}, plant=plant)


@pytest.mark.parametrize("value", [1.0, -0.1, float("nan")])
def test_a_pole_outside_zero_to_one_is_refused_by_name(value):
    with pytest.raises(ValueError, match="trajectory_pole="):
        IDRNN(trajectory_pole=value)


def test_innovation_given_to_algorithm_3_is_refused_by_name():
    with pytest.raises(ValueError, match=r"innovation=1.0 is read by Algorithm 2 only"):
        IDRNN(delay=5, innovation=1.0)
    with pytest.raises(ValueError, match="innovation=0.5"):
        ic.controllers.make("idrnn", plant=ic.plants.make("fopdt"), delay=20, innovation=0.5)
    assert IDRNN(delay=5, innovation=0.0, n_r=10).delay == 5
    assert IDRNN(dead_time=3, innovation=1.0, n_r=10).innovation == 1.0
