"""Small scenarios shared by the comparison tests (fast: few ticks, small reservoirs)."""

from __future__ import annotations

from pathlib import Path

TINY = """
[scenario]
name = "{name}"
description = "test scenario"
steps = {steps}
seeds = {seeds}

[metrics]
last = 50

[[plants]]
name = "rnn-converging"
paper = {{ figure = "Fig. 2", value = 0.0006 }}

[[plants]]
name = "linear-oscillator"
steps = {steps2}
metrics = {{ window = 60, tolerance = 0.5 }}

[[controllers]]
name = "idrnn"
label = "idrnn-small"
params = {{ n_r = {n_r}, warmup = 20 }}
[controllers.per_plant.linear-oscillator]
delay = 5

[[controllers]]
name = "idrnn-paper-literal"
label = "literal-small"
params = {{ n_r = {n_r} }}
"""


def tiny(tmp_path: Path, name: str = "tiny", steps: int = 120, seeds: int = 2, n_r: int = 20,
         steps2: int | None = None) -> Path:
    """Write a tiny scenario file and return its path."""
    path = tmp_path / f"{name}.toml"
    path.write_text(TINY.format(name=name, steps=steps, seeds=seeds, n_r=n_r,
                                steps2=steps2 or steps))
    return path
