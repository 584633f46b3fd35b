"""The leaky reservoir of the paper's equation (1), shared by the IDRNN and the DRA.

Equation (1), first line::

    v_r[t] = (1 - l tau) v_r[t-1] + tau W_r . (s(v_r[t-1]), inputs[t-1])

with ``W_r = (W_rr  W_in)``: the recurrent weights ``W_rr`` (``n_r x n_r``, entries
``N(0, sigma^2)``) and the input weights, one block per input group (for the IDRNN ``W_rp``
with std ``kappa`` and ``W_ra`` with std ``gamma``).  ``s(x) = tanh(x + bias)`` (paper:
``bias = 0.01``, so that ``v_r = 0`` is no equilibrium).

The paper's reading 1 (docs/readings.rst): literally ``W_rr`` entries ``N(0, sigma^2)`` with
``sigma = 1.5``, ``n_r = 100`` give a spectral radius of about 15 and a saturated reservoir.
The paper's remark that ``sigma > 1`` gives spontaneous activity is the classical result for
entries ``N(0, sigma^2 / n_r)``: ``scale="sqrt_n"`` (the default) divides the std by
``sqrt(n_r)``; ``scale="literal"`` does not.

Examples
--------
>>> import numpy as np
>>> res = Reservoir.random(100, [1, 1], input_std=[0.1, 0.1], sigma=1.5, seed=0)
>>> v = np.zeros(100)
>>> res.step(v, np.array([0.5, 0.0])).shape
(100,)
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .seeding import generator
from .validation import check_array, check_choice, check_int, check_real

SCALES = ("sqrt_n", "literal")


class Reservoir:
    """Fixed random weights and the leaky update of equation (1).

    Parameters
    ----------
    W_rr : ndarray, shape (n_r, n_r)
        Recurrent weights.
    W_in : ndarray, shape (n_r, n_in)
        Input weights (the IDRNN's ``(W_rp W_ra)``).
    leak, tau : float
        ``l`` and ``tau`` of equation (1) (paper: 1 and 0.1).
    bias : float
        ``s(x) = tanh(x + bias)`` (paper: 0.01).
    """

    def __init__(self, W_rr, W_in, *, leak: float = 1.0, tau: float = 0.1, bias: float = 0.01):
        W_rr = check_array("W_rr", W_rr)
        if W_rr.ndim != 2 or W_rr.shape[0] != W_rr.shape[1]:
            raise ValueError(f"W_rr has shape {W_rr.shape}: expected a square (n_r, n_r) matrix")
        self.W_rr = W_rr
        self.W_in = check_array("W_in", W_in, (W_rr.shape[0], np.shape(W_in)[-1]))
        self.leak = check_real("leak", leak, low=0.0)
        self.tau = check_real("tau", tau, low=0.0, low_open=True)
        self.bias = check_real("bias", bias)
        self.decay = 1.0 - self.leak * self.tau
        n = self.n_r
        self._s, self._inputs_part, self._scaled = np.empty(n), np.empty(n), np.empty(n)
        # roll's buffers: the drive and the activity side by side, so that one product by
        # (tau, 1 - l tau) scales both; the constants as vectors (an array operand costs a
        # ufunc call less time than a Python float, for the same products and sums).  No
        # views kept: a deep copy or a pickle would part them from their base.
        scale = np.concatenate([np.full(n, self.tau), np.full(n, self.decay)])
        self._bias_n, self._tau_n, self._decay_n = (np.full(n, c) for c in
                                                    (self.bias, self.tau, self.decay))
        self._roll_buffers = (self._s, self._inputs_part, self._bias_n, np.empty(2 * n), scale)

    @classmethod
    def random(cls, n_r: int, input_sizes: Sequence[int], *, input_std: Sequence[float],
               sigma: float = 1.5, scale: str = "sqrt_n", seed=None, **kwargs) -> Reservoir:
        """Draw ``W_rr`` and one input block per entry of ``input_sizes`` (stds ``input_std``)."""
        n_r = check_int("n_r", n_r, low=1)
        sigma = check_real("sigma", sigma, low=0.0)
        check_choice("scale", scale, SCALES)
        if len(input_std) != len(input_sizes):
            raise ValueError(f"input_std={list(input_std)} needs one std per input group "
                             f"({len(input_sizes)})")
        rng = generator(seed)
        std = sigma / np.sqrt(n_r) if scale == "sqrt_n" else sigma
        W_rr = rng.normal(0.0, std, (n_r, n_r))
        blocks = [rng.normal(0.0, check_real("input_std", s, low=0.0), (n_r, check_int(
            "input size", m, low=1))) for m, s in zip(input_sizes, input_std, strict=True)]
        return cls(W_rr, np.hstack(blocks), **kwargs)

    @property
    def n_r(self) -> int:
        """Number of reservoir neurons."""
        return self.W_rr.shape[0]

    @property
    def n_in(self) -> int:
        """Number of inputs."""
        return self.W_in.shape[1]

    def activation(self, v_r: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """``s(v_r) = tanh(v_r + bias)``."""
        out = np.add(v_r, self._bias_n, out=out)  # the constants as vectors: as in roll
        return np.tanh(out, out=out)

    def drive(self, v_r: np.ndarray, inputs: np.ndarray, W_in=None, out=None) -> np.ndarray:
        """``W_rr s(v_r) + W_in inputs`` (``W_in`` may be a column block of the input weights),
        into ``out`` if given (no other allocation)."""
        s = self.activation(v_r, out=self._s)
        h = self.W_rr.dot(s, out)  # ndarray.dot: np.dot without its dispatch layer
        part = (self.W_in if W_in is None else W_in).dot(inputs, self._inputs_part)
        return np.add(h, part, out=h)

    def advance(self, v_r: np.ndarray, drive: np.ndarray, out=None) -> np.ndarray:
        """Equation (1): ``(1 - l tau) v_r + tau drive``, into ``out`` if given (which may be
        ``v_r``; ``drive`` is left as it is)."""
        scaled = np.multiply(drive, self._tau_n, out=self._scaled)
        out = np.multiply(v_r, self._decay_n, out=out)
        return np.add(out, scaled, out=out)

    def step(self, v_r: np.ndarray, inputs: np.ndarray, out=None) -> np.ndarray:
        """One update of equation (1) from ``v_r`` with ``inputs`` (new array unless ``out``,
        which may be ``v_r``): :meth:`roll` through one row."""
        return self.roll(v_r, np.asarray(inputs).reshape(1, -1), out=out)

    def roll(self, v_r: np.ndarray, inputs: np.ndarray, readout: np.ndarray | None = None,
             out: np.ndarray | None = None) -> np.ndarray:
        """Equation (1) from ``v_r`` with each row of ``inputs`` (``T x n_in``, C order) in
        turn; with ``readout`` (``q x n_r``), each step writes its prediction ``readout v_r``
        over the first ``q`` inputs of the next row (the stimuli of the next step), so
        ``T - 1`` steps run and the last row receives the last prediction.  The activity
        reached goes into ``out`` (new array unless given; it may be ``v_r``).

        Each step is ``advance(v_r, drive(v_r, x))``, operation for operation (the same bits):
        that step with the Python layers and scalar operands taken out.

        Examples
        --------
        >>> import numpy as np
        >>> res = Reservoir(np.zeros((2, 2)), np.ones((2, 2)), tau=0.5, bias=0.0)
        >>> inputs = np.array([[0.0, 1.0], [0.0, 1.0], [0.0, 0.0]])
        >>> res.roll(np.zeros(2), inputs, np.ones((1, 2))).tolist(), inputs[1:, 0].tolist()
        ([1.25, 1.25], [1.0, 2.5])
        """
        if inputs.ndim != 2 or inputs.shape[1] != self.W_in.shape[1]:
            raise ValueError(f"inputs has shape {inputs.shape}: expected (T, {self.n_in})")
        s, part, bias, hv, scale = self._roll_buffers
        h, v = hv[: s.size], hv[s.size :]
        recurrent, feed = self.W_rr.dot, self.W_in.dot
        add, multiply, tanh = np.add, np.multiply, np.tanh
        if readout is None:
            steps, predict, predictions = inputs.shape[0], None, None
        else:
            steps, predict = inputs.shape[0] - 1, readout.dot
            predictions = inputs[1:, : readout.shape[0]]
        v[...] = v_r
        for k in range(steps):
            x = inputs[k]
            add(v, bias, s)  # s(v_r) = tanh(v_r + bias)
            tanh(s, s)
            recurrent(s, h)  # the drive W_rr s(v_r) + W_in x
            feed(x, part)
            add(h, part, h)
            multiply(hv, scale, hv)  # (1 - l tau) v_r + tau drive
            add(v, h, v)
            if predict is not None:
                predict(v, predictions[k])
        if out is None:
            return v.copy()
        out[...] = v
        return out

    def spectral_radius(self) -> float:
        """Largest eigenvalue modulus of ``W_rr``."""
        return float(np.max(np.abs(np.linalg.eigvals(self.W_rr))))
