"""MultiNEAT networks as plain data, and their activation in numpy (no MultiNEAT needed).

The authors' control step is ``Flush(); Input(x); Activate(); Activate(); Output()``.
MultiNEAT's ``Activate`` is a synchronous update: every link's signal is computed from the
previous activations, summed per target, and every non-input neuron passes its sum through
its activation function ``f(sum; a, b)`` (``Activate`` ignores the neurons' bias field; the
bias reaches the net through the bias *input*). From a flushed (all-zero) state, n
activations are n matrix products, done here for all control steps of an episode at once.
"""
from __future__ import annotations

from typing import Any

import numpy as np

# MultiNEAT 0.12's activation functions (NeuralNetwork.cpp), as functions of (x, a, b).
FUNCTIONS = {
    "signed_sigmoid": lambda x, a, b: (1.0 / (1.0 + np.exp(-a * x - b)) - 0.5) * 2.0,
    "unsigned_sigmoid": lambda x, a, b: 1.0 / (1.0 + np.exp(-a * x - b)),
    "tanh": lambda x, a, b: np.tanh(x * a),
    "tanh_cubic": lambda x, a, b: np.tanh(x * x * x * a),
    "signed_step": lambda x, a, b: np.where(x > b, 1.0, -1.0),
    "unsigned_step": lambda x, a, b: np.where(x > 0.5 + b, 1.0, 0.0),
    "signed_gauss": lambda x, a, b: (np.exp(-a * x * x + b) - 0.5) * 2.0,
    "unsigned_gauss": lambda x, a, b: np.exp(-a * x * x + b),
    "abs": lambda x, a, b: np.abs(x + b),
    "signed_sine": lambda x, a, b: np.sin(x * a + b),
    "unsigned_sine": lambda x, a, b: (np.sin(x * a + b) + 1.0) / 2.0,
    "linear": lambda x, a, b: x + b,
    "relu": lambda x, a, b: np.maximum(x, 0.0),
    "softplus": lambda x, a, b: np.log(1.0 + np.exp(x)),
}
INPUT_TYPES = ("input", "bias")


def _name(enum_value: Any) -> str:
    # Every gene of every genome names its type and activation, every generation: reading a
    # pybind11 enum's ``name`` costs ~10x a dict look-up. The key holds the type because
    # MultiNEAT's enums of different types compare equal by number.
    try:
        key = (type(enum_value), enum_value)
        return _NAMES[key]
    except KeyError:
        name = _NAMES[key] = _enum_name(enum_value)
        return name
    except TypeError:  # unhashable
        return _enum_name(enum_value)


def _enum_name(enum_value: Any) -> str:
    return str(getattr(enum_value, "name", enum_value)).split(".")[-1].lower()


_NAMES: dict[tuple[type, Any], str] = {}


def genome_data(genome: Any) -> dict:
    """A MultiNEAT genome as plain data: its neuron genes and link genes, in gene order."""
    neurons = [
        {"id": int(n.ID), "type": _name(n.Type), "activation": _name(n.ActFunction), "a": float(n.A),
         "b": float(n.B), "bias": float(n.Bias), "time_constant": float(n.TimeConstant)}
        for n in genome.NeuronGenes
    ]
    links = [
        {"from": int(l.FromNeuronID), "to": int(l.ToNeuronID), "innovation": int(l.InnovationID),
         "weight": float(l.Weight), "recurrent": bool(l.IsRecurrent)}
        for l in genome.LinkGenes
    ]
    return {"id": int(genome.GetID()), "neurons": neurons, "links": links}


class CompiledNetwork:
    """One genome's network as arrays: weights [N, N] (target, source), per-neuron a, b, f."""

    def __init__(self, data: dict):
        neurons = data["neurons"]
        index = {n["id"]: i for i, n in enumerate(neurons)}
        types = [n["type"] for n in neurons]
        self.n_inputs = sum(t in INPUT_TYPES for t in types)
        if any(t in INPUT_TYPES for t in types[self.n_inputs:]):
            raise ValueError("MultiNEAT genome with input neurons after other neurons")
        self.outputs_index = np.array([i for i, t in enumerate(types) if t == "output"], dtype=int)
        n = len(neurons)
        self.weights = np.zeros((n, n))
        for link in data["links"]:  # parallel links add up, as MultiNEAT sums their signals
            self.weights[index[link["to"]], index[link["from"]]] += link["weight"]
        self.a = np.array([nn["a"] for nn in neurons])
        self.b = np.array([nn["b"] for nn in neurons])
        # group the non-input neurons by activation function
        self.groups: list[tuple[Any, np.ndarray]] = []
        for name in sorted({nn["activation"] for nn in neurons[self.n_inputs:]}):
            if name not in FUNCTIONS:
                raise ValueError(f"MultiNEAT activation function {name!r} is not implemented here")
            idx = np.array([i for i in range(self.n_inputs, n) if neurons[i]["activation"] == name], dtype=int)
            self.groups.append((FUNCTIONS[name], idx))

    def outputs(self, inputs: np.ndarray, activations: int = 2) -> np.ndarray:
        """Outputs [K, O] for inputs [K, I]: per row, flush, input, ``activations`` x Activate."""
        inputs = np.asarray(inputs, dtype=float)
        if inputs.shape[1] != self.n_inputs:
            raise ValueError(f"{inputs.shape[1]} inputs for a network with {self.n_inputs} (bias included)")
        act = np.zeros((inputs.shape[0], self.weights.shape[0]))
        act[:, : self.n_inputs] = inputs
        for _ in range(activations):
            total = act @ self.weights.T
            new = act.copy()
            for f, idx in self.groups:
                new[:, idx] = f(total[:, idx], self.a[idx], self.b[idx])
            act = new
        return act[:, self.outputs_index]
