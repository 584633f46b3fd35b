"""Checkpoints: save/load of every controller, and states that belong to their controller
(issue 30, item 7 of its "Why")."""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest

import ideomotor_ctrl as ic

PLANT = ic.plants.make("rnn-converging", seed=1)
REF = ic.targets.sine(period=50)

MAKERS = {
    "idrnn": lambda seed=0, **kw: ic.IDRNN(seed=seed, n_r=20, warmup=10, **kw),
    "idrnn-delayed": lambda seed=0, **kw: ic.IDRNN(seed=seed, n_r=20, delay=3, **kw),
    "dra": lambda seed=0, **kw: ic.DRA(seed=seed, n_r=20, delay=3, **kw),
    "pid": lambda seed=0, **kw: ic.PID(kp=0.4, ki=0.1, **kw),
    "nepsac": lambda seed=0, **kw: ic.NEPSAC(model=PLANT, N2=8, **kw),
}


def _ticks(ctrl, start: int, stop: int) -> np.ndarray:
    """Drive ``ctrl`` open loop with a fixed measurement sequence; returns its actions."""
    rng = np.random.default_rng(5)
    ys = rng.normal(0.0, 0.3, (stop, 1))
    preview = int(getattr(ctrl, "preview", 0) or 0)
    rs = ic.targets.as_array(REF, stop + preview)
    return np.array([ctrl.step(ys[k], rs[k + preview]) for k in range(start, stop)])


@pytest.mark.parametrize("name", sorted(MAKERS))
def test_save_and_load_resume_bit_for_bit(tmp_path, name):
    """Item 7: save(path) then load(path) into a fresh controller of the same configuration
    and seed continues exactly as the uninterrupted one (main had no save/load)."""
    make = MAKERS[name]
    full = _ticks(make(), 0, 60)
    first = make()
    _ticks(first, 0, 30)
    path = first.save(tmp_path / f"{name}.npz")
    resumed = make().load(path)
    np.testing.assert_array_equal(_ticks(resumed, 30, 60), full[30:])
    with np.load(path) as z:
        meta = json.loads(str(z["meta"]))
    assert meta["class"].endswith(type(first).__name__)
    assert meta["versions"]["numpy"] == np.__version__ and "ideomotor-ctrl" in meta["versions"]
    assert {"configuration", "seed", "fingerprint", "checksum"} <= set(meta)


@pytest.mark.parametrize("name", ["idrnn", "dra"])
def test_a_state_of_another_seed_is_refused(tmp_path, name):
    """Item 7: on main `b.set_state(a.get_state())` with another seed was accepted (and then
    behaved differently)."""
    a, b = MAKERS[name](seed=0), MAKERS[name](seed=1)
    with pytest.raises(ValueError, match="another configuration or seed"):
        b.set_state(a.get_state())
    with pytest.raises(ValueError, match="seed differs"):
        b.load(a.save(tmp_path / "a.npz"))


def test_a_state_of_another_configuration_is_refused(tmp_path):
    """Item 7: same shape, another forgetting factor: refused by set_state and by load, which
    names the parameter that differs."""
    a = ic.IDRNN(seed=0, n_r=20, lambda_p=0.99)
    b = ic.IDRNN(seed=0, n_r=20, lambda_p=0.98)
    assert a.get_state().shape == b.get_state().shape
    with pytest.raises(ValueError, match="another configuration or seed"):
        b.set_state(a.get_state())
    with pytest.raises(ValueError, match=r"configuration differs in \[.*'lambda_p'\]"):
        b.load(a.save(tmp_path / "a.npz"))
    pid = ic.PID(kp=1.0)
    with pytest.raises(ValueError, match="another configuration"):
        ic.PID(kp=2.0).set_state(pid.get_state())
    ic.PID(kp=1.0, seed=7).set_state(pid.get_state())  # the PID's seed is no part of it


def test_a_non_finite_state_is_refused_naming_the_part():
    """Item 7: on main an all-NaN state escaped as `cannot convert float NaN to integer`."""
    ctrl = MAKERS["idrnn"]()
    with pytest.raises(ValueError, match=r"non-finite entries \(\w+ = nan\)"):
        ctrl.set_state(np.full(ctrl.get_state().shape, np.nan))
    state = ctrl.get_state()
    state[-1] = np.inf
    with pytest.raises(ValueError, match="non-finite"):
        ctrl.set_state(state)
    with pytest.raises(ValueError, match="shape"):
        ctrl.set_state(state[:-1])


def test_a_plain_vector_of_the_right_shape_is_accepted():
    """A state without a fingerprint (python-control's state vector) still loads."""
    a, b = MAKERS["idrnn"](), MAKERS["idrnn"]()
    _ticks(a, 0, 20)
    b.set_state(np.asarray(a.get_state()).copy())
    np.testing.assert_array_equal(b.get_state(), a.get_state())


def test_a_damaged_or_foreign_checkpoint_file_is_refused(tmp_path):
    """Item 7: a file whose state was changed fails its checksum; another class is named."""
    ctrl = MAKERS["idrnn"]()
    path = ctrl.save(tmp_path / "c.npz")
    with np.load(path) as z:
        state, meta = z["state"].copy(), z["meta"].copy()
    state[3] += 1e-12
    np.savez(path, state=state, meta=meta)
    with pytest.raises(ValueError, match="checksum"):
        MAKERS["idrnn"]().load(path)
    with pytest.raises(ValueError, match="is of .*PID"):
        MAKERS["idrnn"]().load(ic.PID().save(tmp_path / "pid.npz"))
    (tmp_path / "junk.npz").write_bytes(b"not a checkpoint")
    with pytest.raises(ValueError, match="unreadable"):
        MAKERS["idrnn"]().load(tmp_path / "junk.npz")


def test_a_checkpoint_keeps_its_fingerprint_through_copy_and_pickle():
    state = MAKERS["dra"]().get_state()
    for twin in (state.copy(), pickle.loads(pickle.dumps(state)), state[...]):
        assert twin.fingerprint == state.fingerprint
    with pytest.raises(ValueError, match="another configuration or seed"):
        MAKERS["dra"](seed=3).set_state(pickle.loads(pickle.dumps(state)))


def test_an_unpickled_idrnn_keeps_its_state_views_on_its_flat_vector():
    ctrl = ic.IDRNN(seed=0, n_r=20, warmup=5)
    ic.simulate(ic.plants.make("rnn-converging", seed=0), ctrl, ic.targets.sine(period=100), 30)
    twin = pickle.loads(pickle.dumps(ctrl))
    s = twin.state
    assert twin._weights is s  # the weights a tick reads are still the state's
    for name in s.layout:
        assert np.shares_memory(getattr(s, name), s.flat), name
    np.testing.assert_array_equal(s.flat, ctrl.state.flat)
    y, r = np.array([0.1]), np.array([0.2])
    ctrl.step(y, r), twin.step(y, r)
    np.testing.assert_array_equal(twin.get_state(), ctrl.get_state())  # get_state follows
