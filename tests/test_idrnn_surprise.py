"""The action after a surprise (``surprise_ratio``, ``surprise_ticks``): when the perception's
squared error on ``y[k]`` exceeds the ratio times its running mean, the action of that tick
and the next ``surprise_ticks - 1`` is line 8's motor target; the running mean and the ticks
left are state (a checkpoint resumes them); off it leaves no trace; bad values and a dead time
are refused by name; on the first-order lag's load it answers at once."""

import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl import metrics
from ideomotor_ctrl.controllers.idrnn import IDRNN
from ideomotor_ctrl.controllers.idrnn.surprise import MEMORY
from ideomotor_ctrl.seeding import seed_streams

KW = {"n_r": 20, "warmup": 10}


def stimuli(ticks: int = 800, jump_at: int = 700) -> tuple[np.ndarray, np.ndarray]:
    """A calm output with one jump, the unmeasured disturbance a surprise answers (the calm
    long enough for the running mean to forget the perception's first errors)."""
    rng = np.random.default_rng(0)
    y = 0.2 + rng.normal(0.0, 1e-3, (ticks, 1))
    y[jump_at:] += 0.3
    return y, np.full((ticks, 1), 0.2)


def test_a_jump_makes_the_action_line_8s_target_for_surprise_ticks():
    ctrl = IDRNN(seed=1, surprise_ratio=50.0, surprise_ticks=4, **KW)
    ys, rs = stimuli()
    mean, acted = None, []
    for k, (y, r) in enumerate(zip(ys, rs, strict=True)):
        before = ctrl.state.surprise.copy()
        u = ctrl.step(y, r)
        error2 = float(np.sum((y - ctrl.signals()["prediction"]) ** 2))
        if k == KW["warmup"]:
            mean = error2
        elif k > KW["warmup"]:
            fired = before[1] > 0 or error2 > 50.0 * before[0]
            np.testing.assert_allclose(before[0], mean, rtol=1e-12)
            if fired:
                acted.append(k)
                target = ctrl.signals()["motor_target"]
                np.testing.assert_array_equal(u, np.clip(target, *ctrl.action_range))
            mean = MEMORY * mean + (1 - MEMORY) * error2
    assert acted[:4] == [700, 701, 702, 703]  # the jump, and the three ticks after it
    assert ctrl.state.surprise[1] == 0.0


def test_off_it_leaves_no_trace_and_its_state_resumes_from_a_checkpoint():
    names = {"surprise_ratio", "surprise_ticks", "surprise_hold"}
    off = IDRNN(seed=1, surprise_ratio=0.0, **KW)
    assert "surprise" not in off.state.layout and not names & set(off.params)
    assert not names & set(ic.controllers.resolve("idrnn", {"dead_time": 5}))
    on = IDRNN(seed=1, surprise_ratio=50.0, **KW)
    assert names <= set(on.params) and on.state.surprise.shape == (3,)
    ys, rs = stimuli()
    for y, r in zip(ys[:702], rs[:702], strict=True):
        on.step(y, r)
    assert on.state.surprise[1] > 0  # a checkpoint in the middle of a surprise
    twin = IDRNN(seed=1, surprise_ratio=50.0, **KW)
    twin.set_state(on.get_state())
    for y, r in zip(ys[702:], rs[702:], strict=True):
        assert np.array_equal(on.step(y, r), twin.step(y, r))


@pytest.mark.parametrize("kw, match", [({"surprise_ratio": -1.0}, "surprise_ratio=-1.0"),
                                       ({"surprise_ratio": "x"}, "surprise_ratio='x'"),
                                       ({"surprise_ticks": 0}, "surprise_ticks=0"),
                                       ({"surprise_ratio": 10.0, "dead_time": 5},
                                        "surprise_ratio=10.0 needs dead_time=0")])
def test_bad_values_are_refused_by_name(kw, match):
    with pytest.raises((TypeError, ValueError), match=match):
        IDRNN(**kw)


def test_the_first_order_lag_answers_its_load_at_once():
    ss = seed_streams(1000)  # a tuning seed
    times = []
    for ratio in (0.0, 100.0):
        plant = ic.plants.make("first-order-lag", seed=ss[0], load=1.0, load_time=250.0)
        ctrl = ic.controllers.make("idrnn", seed=ss[1], plant=plant, surprise_ratio=ratio)
        run = ic.simulate(plant, ctrl, ic.targets.square_wave(period=2000, amplitude=0.5), 3000)
        times.append(metrics.recovery_time(run.y, run.r, at=2500, threshold=0.05, dt=0.1))
    assert times == [0.3, 0.0]


def test_on_where_rls_tracks_by_algorithm_2_and_off_elsewhere():
    p = ic.controllers.resolve("idrnn", {})  # studies/control_tasks/surprise_action.md
    assert (p["surprise_ratio"], p["surprise_ticks"], p["surprise_hold"]) == (100.0, 5, 10)
    names = {"surprise_ratio", "surprise_ticks", "surprise_hold"}
    for kw in ({"delay": 5}, {"delay": 20}, {"dead_time": 5}, {"learning": "lms"},
               {"learn": False}, {"motor_goal": "reward", "n_y": 2}):
        assert not names & set(ic.controllers.resolve("idrnn", kw)), kw
    assert not names & set(ic.controllers.resolve("idrnn-paper-literal", {}))


def test_a_sine_never_holds_the_reference_still_so_nothing_acts():
    ctrl = IDRNN(seed=1, surprise_ratio=1.0, **KW)  # every error above the mean would act
    plant = ic.plants.make("rnn-converging", seed=3)
    ic.simulate(plant, ctrl, ic.targets.sine(period=100), 300)
    assert ctrl.state.surprise[2] == 0.0 and ctrl.state.surprise[1] == 0.0
