"""
PID, NMPC, DRA and IDRNN on the heating tank
============================================

The heating tank (docs/plants.rst section 3): cold water flows through a heated tank and a
pipe; the action is the flow (2 to 10 L/min), the measurement the temperature at the pipe's
end, sampled every 2 s.  More flow means colder water *and* a shorter transport delay, so the
plant is nonlinear with a delay that depends on the action.  The reference is the paper's
benchmark profile (a 900-tick, 30-minute cycle of ramps and plateaus).

Four controllers, each as the package's comparisons make them:

- a PID tuned by a relay experiment on the plant (``pid-relay``, Astrom-Hagglund and
  Ziegler-Nichols);
- NEPSAC, a nonlinear MPC that is *given the plant's equations* as its model (``nepsac``,
  horizon 80 ticks, 3 moves, the reference known 20 ticks ahead);
- the DRA (docs/plants.rst section 4), a model-free inverse-model learner, with the paper's
  parameters;
- the delayed IDRNN (``delay=20``) with the paper's heating-tank settings, started at random.

The index over time is the paper's: the mean absolute error over the last 900 ticks (one
period of the profile), in degC, here on the reference each controller was given
(:func:`ideomotor_ctrl.metrics.sliding_l1`).

This is a short run: 4500 ticks (2 h 30 min of plant time, five cycles), where the paper's
comparison runs 50 000 ticks and starts the IDRNN from a recording of the DRA.  That
comparison, with 12 seeds and the paper's timing of the reference, is
``comparisons/heating-tank.toml`` (run with ``ideomotor-ctrl compare heating-tank``; its
table is on the results page).

What to see: at the end of the run NEPSAC, which knows the plant, has the lowest index, the
DRA comes next without any model, then the PID, tuned once around one operating point; the
IDRNN at random is still far behind after 4500 ticks, which is why the paper initialises it
from the DRA.
"""

# %%
# Make the controllers and run them
# ---------------------------------
import matplotlib.pyplot as plt
import numpy as np

import ideomotor_ctrl as ic

STEPS, WINDOW = 4500, 900
plant = ic.plants.make("heating-tank")
reference = ic.targets.heating_tank_profile()
paper_rls = {"lambda_p": 0.9999, "lambda_a": 0.9999, "lambda_f": 0.9999, "mu_p": 1e-6,
             "mu_a": 1e-6, "mu_f": 1e-6}
controllers = {
    "PID (relay-tuned)": ic.controllers.make("pid-relay", plant=plant),
    "NEPSAC (plant as model)": ic.controllers.make("nepsac", plant=plant, N2=80, Nu=3,
                                                   look_ahead=True, preview=20),
    "DRA": ic.controllers.make("dra", seed=1, plant=plant, delay=20),
    "IDRNN (delay=20, at random)": ic.controllers.make("idrnn", seed=2, plant=plant, delay=20,
                                                        u_min=-1.0, u_max=1.0, **paper_rls),
}
runs = {label: ic.simulate(plant, ctrl, reference, steps=STEPS)
        for label, ctrl in controllers.items()}
index = {label: ic.metrics.sliding_l1(run.y, run.r, window=WINDOW).ravel()
         for label, run in runs.items()}
for label, run in runs.items():
    print(f"{label}: {run.status}, index at tick {STEPS} (last {WINDOW} ticks) "
          f"{index[label][-1]:.3f} degC")

# %%
# Temperature, flow and the index
# -------------------------------
minutes = np.arange(STEPS) * plant.dt / 60.0
fig, ax = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
ax[0].plot(minutes, runs["DRA"].r[:, 0], "k--", lw=1, label="reference r")
for label, run in runs.items():
    ax[0].plot(minutes, run.y[:, 0], lw=0.7, label=label)
    ax[1].plot(minutes, run.u[:, 0], lw=0.5)
ax[0].set(ylabel="outlet temperature y (degC)", title="heating tank, benchmark profile")
ax[0].legend(loc="upper right", fontsize=7, ncol=2)
ax[1].set(ylabel="flow u (L/min)")
for label, values in index.items():
    ax[2].plot(minutes[WINDOW - 1:], values[-(STEPS - WINDOW + 1):], label=label)
ax[2].set(xlabel="time (min)", ylabel=f"index: mean |y - r| over {WINDOW} ticks (degC)")
ax[2].set_yscale("log")
fig.tight_layout()

# %%
# What the example says, checked
# ------------------------------
final = {label: values[-1] for label, values in index.items()}
nepsac, dra = final["NEPSAC (plant as model)"], final["DRA"]
pid, idrnn = final["PID (relay-tuned)"], final["IDRNN (delay=20, at random)"]
assert nepsac < dra < pid < idrnn, final
