"""The future read-out that also reads the perception (``future_from_perception``, Algorithm 3):
[15]'s observation, [18]'s read-out and line 8's target against their formulas written out, the
option off (or without ``delay``) bit for bit the run without it, copies and the frozen form."""

import copy
import pickle

import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl.controllers.idrnn import IDRNN, IDRNNConfig

D, N_R = 3, 20


def stimuli(ticks: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Stimuli and targets a controller is stepped with, open loop."""
    rng = np.random.default_rng(seed)
    return rng.normal(0.0, 0.5, (ticks, 1)), rng.normal(0.0, 0.5, (ticks, 1))


def controller(**kw) -> IDRNN:
    """A small Algorithm 3 with the option, line 1 off, line 8 aiming at ``r`` itself (no
    ``future_innovation``, no integral action shifting it) and no action limits."""
    kw = {"delay": D, "n_r": N_R, "future_from_perception": True, "warmup": 0, "mu_f": 0.0,
          "mu_p": 0.0, "mu_a": 0.0, "u_start": np.inf, "widen_after": 0,
          "future_innovation": 0.0, "integral_gain": 0.0} | kw
    return IDRNN(seed=1, **kw)


def run_ticks(ctrl: IDRNN, ticks: int) -> list[dict]:
    """Steps ``ctrl``; per tick the state before it (copies) and the signals after it."""
    ys, rs = stimuli(ticks)
    out = []
    for y, r in zip(ys, rs, strict=True):
        s = ctrl.state
        before = {k: getattr(s, k).copy() for k in s.layout}
        ctrl.step(y, r)
        out.append({"before": before, "y": y, "r": r,
                    "signals": {k: v.copy() for k, v in ctrl.signals().items()}})
    return out


def test_the_state_holds_w_fp_a_stacked_p_f_and_the_history_of_the_perception():
    ctrl = controller(n_y=2, controlled=(1,))
    layout = ctrl.state.layout
    assert layout["W_fp"] == (1, 2) and layout["P_f"] == (N_R + 2, N_R + 2)
    assert layout["history_p"] == (D + 1, 2) and layout["history"] == (D + 1, N_R)
    assert np.trace(ctrl.state.P_f) == ctrl.eta * (N_R + 2)
    assert not ctrl.state.W_fp.any()  # W_fp starts at 0, W_fr at its random draw
    assert "W_fp" not in IDRNN(seed=1, delay=D, n_r=N_R,
                               future_from_perception=False).state.layout


def test_15_learns_on_the_reservoir_and_the_perception_that_drove_it_delay_ticks_ago():
    """The history keeps (v_r[k], v_p[k-1]); [15] is one RLS step (Algorithm 1 written out,
    mu = 0) of [W_fr W_fp] towards y[k] on np.concatenate of the history's v_r and v_p of
    tick k - delay."""
    ctrl = controller()
    ticks = run_ticks(ctrl, 12)
    lam = ctrl.lambda_f
    for k in range(D, 12):
        t, b = ticks[k], ticks[k]["before"]
        assert np.array_equal(ticks[k - D]["before"]["v_p"],
                              ticks[k - D + 1]["before"]["history_p"][(k - D) % (D + 1)])
        slot = (k + 1) % (D + 1)  # tick k - delay's, not yet overwritten
        x = np.concatenate([b["history"][slot], b["history_p"][slot]])
        assert np.array_equal(b["history"][slot], ticks[k - D + 1]["before"]["v_r"])
        W, P = np.hstack([b["W_fr"], b["W_fp"]]), b["P_f"]
        g = P @ x / (lam + x @ P @ x)
        W_new = W + np.outer(t["y"] - W @ x, g)
        after = ticks[k + 1]["before"] if k + 1 < 12 else {
            "W_fr": ctrl.state.W_fr, "W_fp": ctrl.state.W_fp}
        np.testing.assert_allclose(after["W_fr"], W_new[:, :N_R], rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(after["W_fp"], W_new[:, N_R:], rtol=1e-10, atol=1e-12)
    assert np.abs(ctrl.state.W_fp).max() > 1e-3  # it learned something


def test_18_reads_the_reservoir_and_the_perception_that_drove_it():
    ctrl = controller()
    ticks = run_ticks(ctrl, 10)
    for k in range(9):
        nxt = ticks[k + 1]["before"]  # the state tick k left
        expected = nxt["W_fr"] @ nxt["v_r"] + nxt["W_fp"] @ ticks[k]["before"]["v_p"]
        np.testing.assert_allclose(ticks[k]["signals"]["future"], expected, rtol=1e-12)


def test_line_8_aims_the_future_read_out_of_the_next_reservoir_at_r():
    """With the motor target as the action, the next reservoir (equation (1) written out) and
    the perception that drives it give [18]'s read-out r: W_fr v' + W_fp v_p = r."""
    ctrl = controller()
    ticks = run_ticks(ctrl, 15)
    res = ctrl.reservoir
    W_rp, W_ra = ctrl.W_rp, ctrl.W_ra
    for t in ticks[D + 2:]:
        b, y_m = t["before"], t["signals"]["motor_target"]
        drive = res.W_rr @ np.tanh(b["v_r"] + res.bias) + W_rp @ b["v_p"] + W_ra @ y_m
        v_next = (1.0 - res.leak * res.tau) * b["v_r"] + res.tau * drive
        np.testing.assert_allclose(b["W_fr"] @ v_next + b["W_fp"] @ b["v_p"], t["r"],
                                   rtol=1e-9, atol=1e-9)


def test_under_nlms_15_is_the_normalised_step_on_the_stacked_observation():
    ctrl = controller(learning="nlms")
    ticks = run_ticks(ctrl, 8)
    k, b = 6, ticks[6]["before"]
    slot = (k + 1) % (D + 1)
    x = np.concatenate([b["history"][slot], b["history_p"][slot]])
    W = np.hstack([b["W_fr"], b["W_fp"]])
    W_new = W + ctrl.lms_rate_p / (1e-6 + x @ x) * np.outer(ticks[k]["y"] - W @ x, x)
    after = ticks[k + 1]["before"]
    np.testing.assert_allclose(np.hstack([after["W_fr"], after["W_fp"]]), W_new, rtol=1e-12)


def same_run(a: IDRNN, b: IDRNN, ticks: int = 300) -> bool:
    """Whether ``a`` and ``b`` give bit for bit the same run on the second-order plant."""
    runs = [ic.simulate(ic.plants.make("second-order", seed=2), c, ic.targets.square_wave(
        period=100, amplitude=0.5), ticks, record=("future",)) for c in (a, b)]
    return all(np.array_equal(getattr(runs[0], k), getattr(runs[1], k)) for k in ("u", "y")) \
        and np.array_equal(runs[0].signals["future"], runs[1].signals["future"])


def test_it_is_on_where_rls_tracks_in_algorithm_3_and_changes_nothing_without_delay():
    plant = ic.plants.make("second-order", seed=2)  # for_plant: Algorithm 3, delay 5
    base = {"n_r": 30, "warmup": 50}
    assert IDRNN.for_plant(plant, seed=3, **base).future_from_perception is True
    for off in ({"learning": "lms"}, {"learning": "nlms"}, {"preset": "paper-literal", "delay": 5},
                {"future_from_perception": False}):
        ctrl = IDRNN.for_plant(plant, seed=3, **base, **off)
        assert ctrl.delay and ctrl.future_from_perception is False, off
        assert "W_fp" not in ctrl.state.layout and "history_p" not in ctrl.state.layout
    assert IDRNN.resolve(base, plant=plant)["future_from_perception"] is True
    assert "future_from_perception" not in IDRNN.resolve(  # off: the key of the run without
        base | {"future_from_perception": False}, plant=plant)
    # without delay (Algorithm 2, and through a dead time) it changes nothing, key included
    for name in ("first-order-lag", "rnn-delayed"):
        p = ic.plants.make(name, seed=0)
        on = IDRNN.for_plant(p, seed=3, future_from_perception=True, **base)
        assert on.params == IDRNN.for_plant(p, seed=3, **base).params
        assert on.params == IDRNN.for_plant(p, seed=3, future_from_perception=False,
                                            **base).params
        assert "W_fp" not in on.state.layout
    assert not same_run(IDRNN.for_plant(plant, seed=3, **base),
                        IDRNN.for_plant(plant, seed=3, future_from_perception=False, **base))


def test_by_default_it_and_mu_f_1e_4_hold_at_short_horizons_only():
    # studies/control_tasks/short_horizon.md: a delay of at most SHORT_HORIZON is short
    from ideomotor_ctrl.controllers.idrnn.config import IDRNNConfig
    from ideomotor_ctrl.controllers.idrnn.defaults import SHORT_HORIZON
    def fp_mu_f(**kw):
        cfg = IDRNNConfig(**kw).resolved()
        return cfg.future_from_perception, cfg.mu_f
    assert fp_mu_f(delay=5) == fp_mu_f(delay=SHORT_HORIZON) == (True, 1e-4)
    assert fp_mu_f(delay=SHORT_HORIZON + 1) == fp_mu_f(delay=55) == (False, 1e-3)
    assert fp_mu_f(delay=18, future_from_perception=True) == (True, 1e-3)
    assert fp_mu_f(delay=5, future_from_perception=False) == (False, 1e-3)
    assert fp_mu_f(delay=5, mu_f=0.01) == (True, 0.01)
    assert fp_mu_f(delay=5, learning="lms") == (False, 1e-3)
    assert fp_mu_f() == (False, 1e-3) == fp_mu_f(dead_time=50)
    assert IDRNN.for_plant(ic.plants.make("non-minimum-phase", seed=0),  # delay 18
                           seed=3).future_from_perception is False


def test_output_is_step_and_copies_pickles_and_checkpoints_run_on_the_same():
    ctrl = controller(warmup=5)
    ys, rs = stimuli(60, seed=4)
    for y, r in zip(ys[:30], rs[:30], strict=True):
        u = ctrl.output(y, r)
        assert np.array_equal(u, ctrl.step(y, r))
    twins = [copy.deepcopy(ctrl), pickle.loads(pickle.dumps(ctrl)), controller(warmup=5)]
    twins[2].set_state(ctrl.get_state())
    for y, r in zip(ys[30:], rs[30:], strict=True):
        u = ctrl.step(y, r)
        assert all(np.array_equal(u, t.step(y, r)) for t in twins)
    # every part of the state (a pickled StateVector's flat vector no longer backs its parts,
    # with or without the option: compared part by part)
    assert all(np.array_equal(getattr(ctrl.state, k), getattr(t.state, k))
               for t in twins for k in ctrl.state.layout)
    assert np.array_equal(ctrl.get_state(), twins[0].get_state())
    assert np.array_equal(ctrl.get_state(), twins[2].get_state())


def test_the_frozen_form_reads_w_fp_too():
    ctrl = controller()
    run_ticks(ctrl, 20)
    f = ctrl.frozen()
    assert f.future_from_perception and np.array_equal(f._weights.W_fp, ctrl.state.W_fp)
    v_p = f.state.v_p.copy()
    y, r = np.array([0.3]), np.array([0.1])
    assert np.array_equal(f.output(y, r), f.step(y, r))
    np.testing.assert_allclose(f.signals()["future"],
                               ctrl.state.W_fr @ f.state.v_r + ctrl.state.W_fp @ v_p)


@pytest.mark.parametrize("value", ["yes", 1, 0.5])
def test_it_is_a_validated_bool(value):
    with pytest.raises(TypeError, match=r"^future_from_perception="):
        IDRNNConfig(future_from_perception=value)
