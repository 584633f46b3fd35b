"""Serial, process and Dask executors give bit-identical numbers on the same scenario."""

from __future__ import annotations

import numpy as np
import pytest
from compare_helpers import tiny

from ideomotor_ctrl.compare import ResultStore, execute, load, run_scenario


def _numbers(out):
    store = ResultStore(out)
    return {k: (store.read(k)[0], store.read_meta(k)) for k in store.keys()}


def test_serial_process_and_dask_agree_bit_for_bit(tmp_path):
    pytest.importorskip("distributed")
    sc = load(tiny(tmp_path, steps=150, seeds=2, n_r=20))
    outs = {}
    for executor, kw in [("serial", {}), ("process", {"jobs": 2}),
                         ("dask", {"jobs": 2, "dask_processes": False})]:
        outs[executor] = tmp_path / executor
        res = run_scenario(sc, outs[executor], executor=executor, report=False, **kw)
        assert res.ran == len(sc.tasks())
    ref = _numbers(outs["serial"])
    assert len(ref) == len(sc.tasks())
    statuses = {m["status"] for _, m in ref.values()}
    assert "finished" in statuses  # a real comparison, not only failures
    for executor in ("process", "dask"):
        got = _numbers(outs[executor])
        assert got.keys() == ref.keys()
        for key, (arrays, meta) in got.items():
            ref_arrays, ref_meta = ref[key]
            assert meta["metrics"] == ref_meta["metrics"], (executor, key)
            assert (meta["status"], meta["end_tick"]) == (ref_meta["status"],
                                                          ref_meta["end_tick"])
            for name, arr in arrays.items():
                assert arr.tobytes() == ref_arrays[name].tobytes(), (executor, key, name)


def test_results_arrive_one_by_one_and_bad_options_fail(tmp_path):
    tasks = load(tiny(tmp_path, steps=50, seeds=1, n_r=10)).tasks()
    seen = []
    keys = [r["key"] for r in execute(tasks, "serial", on_result=lambda r: seen.append(r["key"]))]
    assert keys == seen == [t["key"] for t in tasks]
    with pytest.raises(ValueError, match="executor='threads' is not allowed"):
        list(execute(tasks, "threads"))
    with pytest.raises(ValueError, match="jobs=0 is out of range"):
        list(execute(tasks, "process", jobs=0))
    with pytest.raises(ValueError, match="only used with executor='dask'"):
        list(execute(tasks, "process", scheduler="tcp://127.0.0.1:1"))
    assert np.isfinite(list(execute(tasks[:1]))[0]["arrays"]["y"]).all()
