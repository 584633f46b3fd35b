"""
The paper read literally against the default: what each reading does
=====================================================================

Read word for word, the paper's Algorithm 2 fails on its own random networks
(docs/readings.rst).  The package's default IDRNN differs from the literal one in a list of
parameters, each a place where the paper is ambiguous, wrong as printed, or silent; the two
presets are values of :class:`~ideomotor_ctrl.controllers.idrnn.config.IDRNNConfig`, and the
list below is computed from them, not typed.

For each parameter in which they differ, one run of the default IDRNN with *that one*
parameter switched back to the paper's value, on one draw of ``rnn-oscillatory``
(docs/plants.rst section 1) along the paper's sine, for 2000 ticks.  The readings that mention
the parameter are found in ``docs/readings.rst`` when the example runs.

This is one plant draw and one controller seed: it shows what each switch does to one run, not
how often.  The frequencies, over many draws, are in ``comparisons/random-networks/report.md``
and the measurements behind each default in ``docs/idrnn-defaults.md`` (both on the results
page).

What to see: the default tracks the sine and the literal paper does not; some switches alone
break the run (they are the readings that matter most on this draw), others change little on
their own and matter only together, or on other plants.
"""

# %%
# The parameters in which the presets differ
# ------------------------------------------
import re
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import ideomotor_ctrl as ic
from ideomotor_ctrl.controllers.idrnn import field_names
from ideomotor_ctrl.controllers.idrnn.presets import PRESETS

default, literal = PRESETS["default"].resolved(), PRESETS["paper-literal"].resolved()
switched = [f for f in field_names() if getattr(default, f) != getattr(literal, f)]

readings_rst = None
for folder in [Path.cwd(), *Path.cwd().parents, *Path(ic.__file__).resolve().parents]:
    if (folder / "docs" / "readings.rst").exists():
        readings_rst = (folder / "docs" / "readings.rst").read_text()
        break
sections = re.split(r"^\.\. _reading-(\d+):\s*$", readings_rst or "", flags=re.M)
readings = {int(sections[i]): sections[i + 1] for i in range(1, len(sections), 2)}


def mentioned_in(field: str) -> str:
    """The readings of docs/readings.rst whose text names ``field``."""
    found = [str(n) for n, text in readings.items() if re.search(rf"``{field}\b", text)]
    return ", ".join(found) or "-"


# %%
# One run per switched parameter
# ------------------------------
STEPS = 2000
plant = ic.plants.make("rnn-oscillatory", seed=3)
reference = ic.targets.sine(period=100)


def error_of(ctrl) -> tuple[float, str]:
    """Mean |y - r| over the last 100 ticks (inf when the run did not finish), and the status."""
    run = ic.simulate(plant, ctrl, reference, steps=STEPS)
    return (run.mae(last=100) if run.status == "finished" else np.inf), run.status


base_error, _ = error_of(ic.IDRNN.for_plant(plant, seed=0))
literal_error, literal_status = error_of(ic.IDRNN.for_plant(plant, seed=0,
                                                            preset="paper-literal"))
print(f"default: {base_error:.2e}; paper-literal: {literal_error:.2e} ({literal_status})")
errors = {}
for field in switched:
    paper_value = getattr(literal, field)
    errors[field], status = error_of(ic.IDRNN.for_plant(plant, seed=0, **{field: paper_value}))
    print(f"{field} = {paper_value!r} (default {getattr(default, field)!r}; readings "
          f"{mentioned_in(field)}): {errors[field]:.2e} ({status})")

# %%
# Figure
# ------
ceiling = 10.0  # runs that failed are drawn at the ceiling
order = sorted(switched, key=lambda f: errors[f])
shown = [min(errors[f], ceiling) for f in order]
fig, ax = plt.subplots(figsize=(8, 6.5))
ax.barh(range(len(order)), shown, color=["C3" if e >= 0.1 else "C0" for e in shown])
ax.set_yticks(range(len(order)),
              [f"{f} = {getattr(literal, f)!r} " + (f"(reading {mentioned_in(f)})"
               if mentioned_in(f) != "-" else "(no reading names it)") for f in order],
              fontsize=7)
ax.axvline(base_error, color="k", lw=1, label=f"default ({base_error:.1e})")
ax.axvline(min(literal_error, ceiling), color="C3", lw=1, ls="--", label="paper-literal")
ax.set_xscale("log")
ax.set(xlabel="tracking error: mean |y - r| over the last 100 ticks (a.u.; failed: at 10)",
       ylabel="parameter set to the paper's value (reading)",
       title="default IDRNN with one parameter switched to the paper's value")
ax.legend(fontsize=8, loc="lower right")
fig.tight_layout()

# %%
# What the example says, checked
# ------------------------------
assert base_error < 0.01 and literal_error > 100 * base_error, (base_error, literal_error)
assert any(e >= 0.1 for e in errors.values()) and any(e < 0.01 for e in errors.values()), errors
