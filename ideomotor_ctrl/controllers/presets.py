"""Parameter sets of the IDRNN: the paper's, as printed, and the default (best measured).

``PAPER_LITERAL`` is Algorithms 2 and 3 exactly as printed with the paper's parameters for the
random networks; it fails (PAPER-NOTES.md, first table): the reservoir saturates (W_rr entries
N(0, 1.5^2) with n_r = 100, spectral radius about 15), the motor target misses the division by
tau, and P loses symmetry in float64.  Symmetrisation is off there too, as printed.

``DEFAULT`` is the best reading measured so far (PAPER-NOTES.md, "What made it work", the simpler
set that did as well on 50 unseen seeds), one set for every plant:

=======================  ====================  ================================================
parameter                default (paper)       why
=======================  ====================  ================================================
reservoir_scale          "sqrt_n" ("literal")  item 1: W_rr std sigma/sqrt(n_r); decisive
motor_target             "derivation"          item 2: divide by tau as the derivation after
                         ("printed")           equation (4) does; decisive together with item 1
symmetrize               True (False)          item 3: float64 round-off blows P up otherwise
pr_init_std              1.0 (unspecified)     item 4: better than 0.1, 0.3, 3; 0.01 worse
mu_p, mu_a               1e-10 (1e-6, 1e-3)    the largest single gain: the non-fading terms
                                               shrink the motor weights and so the actions
sigma                    1.0 (1.5)             a less chaotic reservoir (with sqrt_n scaling)
mu_f                     1e-3 (not given)      W_fr overfits at 1e-6 on rnn-delayed
regularizer              "safe" ("first-order")  item 6: P - mu P^2 with mu <= 0.5/||P||, P
                                               stays positive definite whatever eta is
u_min, u_max             -10, 10 (none)        actions and motor target clipped to the range
warmup                   500 (0)               motor learning off, AR(1) babbling actions
                                               (amplitude 1, coefficient 0.9): perception is
                                               learned before it is used
eta                      1 (1; 1e-4 and 1e4    one value for all plants did as well
                         for the delayed)
preview                  delay (0)             the delayed form predicts y[k + delay]: fed
                                               r[k + delay], y tracks r without lag
=======================  ====================  ================================================

Did not help alone (same study): action-rate limits, lambda_a 0.8 to 0.99, lambda_p 0.999 or
scheduled, initial W_pr std 0.3 or 3, eta 0.1 or 10, alpha 0.9; a damped inverse of M biased
the motor target.
"""

from __future__ import annotations

import math

COMMON = {
    "n_r": 100,
    "kappa": 0.1,
    "gamma": 0.1,
    "leak": 1.0,
    "tau": 0.1,
    "alpha": 0.5,
    "bias": 0.01,
    "lambda_p": 0.99,
    "lambda_a": 0.9,
    "inverse_damping": 0.0,
    "babble_amplitude": 1.0,
    "babble_coefficient": 0.9,
    "diagnostics": 0,
    "regularize_every": 1,
    "horizon": 0,
    "explore_amplitude": 0.0,
    "explore_ticks": 0,
    "motor_gate": 0.0,
}

PAPER_LITERAL = COMMON | {
    "sigma": 1.5,
    "reservoir_scale": "literal",
    "motor_target": "printed",
    "symmetrize": False,
    "regularizer": "first-order",
    "pr_init_std": 1.0,
    "eta": 1.0,
    "mu_p": 1e-6,
    "mu_a": 1e-3,
    "mu_f": None,  # not given: mu_p
    "lambda_f": None,  # not given (rnn-delayed): lambda_p
    "u_min": -math.inf,
    "u_max": math.inf,
    "warmup": 0,
    "preview": 0,
}

DEFAULT = COMMON | {
    "sigma": 1.0,
    "reservoir_scale": "sqrt_n",
    "motor_target": "derivation",
    "symmetrize": True,
    "regularizer": "safe",
    "pr_init_std": 1.0,
    "eta": 1.0,
    "mu_p": 1e-10,
    "mu_a": 1e-10,
    "mu_f": 1e-3,
    "lambda_f": None,  # lambda_p
    "u_min": -10.0,
    "u_max": 10.0,
    "warmup": 500,
    "preview": None,  # = delay
    "regularize_every": 10,
}

PRESETS = {"default": DEFAULT, "paper-literal": PAPER_LITERAL}
