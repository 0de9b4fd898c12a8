"""neat-python genomes as arrays: a whole population's open-loop outputs in a few numpy calls.

The authors' controller (MultiNEAT) is flushed before every control step, given the step's
inputs and activated twice. neat-python's ``RecurrentNetwork`` activates synchronously
(every node reads the previous activation's values), so from a flushed state the two
activations are two matrix products, and all K control steps are independent rows::

    h_0 = 0,   h_t = act(bias + response * (W_in u + W_rec h_{t-1})),   outputs = h_T[outputs]

Each genome is compiled once, exactly as ``neat.nn.RecurrentNetwork.create`` prunes it
(only enabled connections touching a node required for the outputs; a node with no such
incoming connection keeps the value 0, as in neat-python, including output nodes).
``tests/test_neat.py`` checks the result against neat-python's own network.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from morphdev.learner import Candidates

#: Codes of the activations the array path implements (index = code).
ACTIVATION_CODES = {"usigmoid": 0, "sigmoid": 1}


def usigmoid_activation(z: float) -> float:
    """MultiNEAT's unsigned sigmoid 1 / (1 + exp(-z)) (slope 1, shift 0).

    neat-python's built-in ``sigmoid`` is steepened (``1/(1+exp(-5z))``), so this one is
    registered under the name ``usigmoid``. The clamp to [-60, 60] only avoids an overflow
    in ``math.exp``; it changes the value by less than 1e-26.
    """
    z = max(-60.0, min(60.0, z))
    return 1.0 / (1.0 + math.exp(-z))


def _apply_activation(z: np.ndarray, codes: np.ndarray) -> np.ndarray:
    """Elementwise activation by node code; the same formulas as the Python functions."""
    out = 1.0 / (1.0 + np.exp(-np.clip(z, -60.0, 60.0)))  # usigmoid
    steep = codes == ACTIVATION_CODES["sigmoid"]
    if steep.any():
        # neat-python's sigmoid: clamp 5 z to [-60, 60].
        sig = 1.0 / (1.0 + np.exp(-np.clip(5.0 * z, -60.0, 60.0)))
        out = np.where(steep, sig, out)
    return out


def required_for_output(inputs: Sequence[int], outputs: Sequence[int], connections) -> set[int]:
    """neat-python's pruning rule (``neat.graphs.required_for_output``), re-used as is."""
    from neat.graphs import required_for_output as neat_required

    return neat_required(list(inputs), list(outputs), list(connections))


@dataclass
class CompiledNet:
    """One genome as arrays over its E evaluated nodes."""

    w_in: np.ndarray  # [E, I] weights from the inputs
    w_rec: np.ndarray  # [E, E] weights between evaluated nodes (target, source)
    bias: np.ndarray  # [E]
    response: np.ndarray  # [E]
    codes: np.ndarray  # [E] activation codes
    out_index: np.ndarray  # [A] index of each output among the evaluated nodes, -1: none


def compile_genome(data: dict, input_keys: Sequence[int], output_keys: Sequence[int]) -> CompiledNet:
    """Compile a genome given as plain data (see ``genome_to_data``) into arrays.

    ``data["connections"]``: dicts with ``in``, ``out``, ``weight`` and optionally
    ``enabled`` (default True); ``data["nodes"]``: dicts with ``key``, ``bias``,
    ``response``, ``activation``, ``aggregation``.
    """
    links = [(c["in"], c["out"], c["weight"], c.get("enabled", True)) for c in data["connections"]]
    nodes = {n["key"]: (n["bias"], n["response"], n.get("activation", "usigmoid"), n.get("aggregation", "sum"))
             for n in data["nodes"]}
    return compile_links(links, nodes, input_keys, output_keys)


def compile_links(links: Sequence[tuple], nodes: dict, input_keys: Sequence[int],
                  output_keys: Sequence[int]) -> CompiledNet:
    """Compile a genome given as ``(in, out, weight, enabled)`` links and
    ``{key: (bias, response, activation, aggregation)}`` nodes into arrays (what
    :func:`compile_genome` does after reading its dicts; the learner reads its genomes
    straight into these tuples)."""
    required = required_for_output(input_keys, output_keys, [(i, o) for i, o, _, _ in links])
    node_inputs: dict[int, list[tuple[int, float]]] = {}
    for i, o, weight, enabled in links:
        if not enabled:
            continue
        if o not in required and i not in required:
            continue
        node_inputs.setdefault(o, []).append((i, float(weight)))
    order = list(node_inputs)
    index = {k: e for e, k in enumerate(order)}
    inputs = {k: j for j, k in enumerate(input_keys)}
    n_e = len(order)
    w_in = np.zeros((n_e, len(input_keys)))
    w_rec = np.zeros((n_e, n_e))
    bias = np.zeros(n_e)
    response = np.ones(n_e)
    codes = np.zeros(n_e, dtype=np.int64)
    for e, key in enumerate(order):
        b, r, act, aggregation = nodes[key]
        if aggregation != "sum":
            raise ValueError(f"node {key}: aggregation {aggregation!r} not supported (only sum)")
        if act not in ACTIVATION_CODES:
            raise ValueError(f"node {key}: activation {act!r} not supported; known: {', '.join(ACTIVATION_CODES)}")
        codes[e] = ACTIVATION_CODES[act]
        bias[e] = float(b)
        response[e] = float(r)
        for src, w in node_inputs[key]:
            if src in inputs:
                w_in[e, inputs[src]] += w
            elif src in index:
                w_rec[e, index[src]] += w
            # else: a source that is never evaluated holds 0 in neat-python; it adds nothing.
    out_index = np.array([index.get(k, -1) for k in output_keys], dtype=np.int64)
    return CompiledNet(w_in, w_rec, bias, response, codes, out_index)


class NeatCandidates(Candidates):
    """A population of compiled genomes; ``outputs`` computes them all at once."""

    def __init__(self, nets: list[CompiledNet], n_inputs: int, n_outputs: int, activations: int = 2,
                 open_loop: bool = True, genes: np.ndarray | None = None):
        if not nets:
            raise ValueError("no genomes to evaluate")
        self.open_loop = open_loop
        self.genes = genes  # the genomes' development genes [P, n], or None
        self.n_inputs = n_inputs
        self.n_outputs = n_outputs
        self.activations = activations
        p = len(nets)
        e_max = max(1, max(len(n.bias) for n in nets))
        # Padded nodes have no weights in or out: their value never reaches an output.
        self.w_in = np.zeros((p, e_max, n_inputs))
        self.w_rec = np.zeros((p, e_max, e_max))
        self.bias = np.zeros((p, e_max))
        self.response = np.ones((p, e_max))
        self.codes = np.zeros((p, e_max), dtype=np.int64)
        self.out_index = np.zeros((p, n_outputs), dtype=np.int64)
        for j, net in enumerate(nets):
            e = len(net.bias)
            self.w_in[j, :e] = net.w_in
            self.w_rec[j, :e, :e] = net.w_rec
            self.bias[j, :e] = net.bias
            self.response[j, :e] = net.response
            self.codes[j, :e] = net.codes
            self.out_index[j] = net.out_index
        self.has_output = self.out_index >= 0
        self.w_rec_t = np.ascontiguousarray(self.w_rec.transpose(0, 2, 1))  # h @ w_rec_t: sum over sources
        self.recurrent = bool(np.any(self.w_rec))

    @property
    def size(self) -> int:
        return self.w_in.shape[0]

    def outputs(self, inputs: np.ndarray) -> np.ndarray:
        """Outputs in [0, 1] for inputs [K, I]: shape [P, K, A] (flush, then ``activations`` updates)."""
        u = np.asarray(inputs, dtype=float)
        if u.ndim != 2 or u.shape[1] != self.n_inputs:
            raise ValueError(f"inputs must have shape [K, {self.n_inputs}], got {u.shape}")
        drive = u @ self.w_in.transpose(0, 2, 1)  # [P, K, E]: the input part of every node's sum
        bias = self.bias[:, None, :]
        resp = self.response[:, None, :]
        codes = self.codes[:, None, :]
        h = np.zeros_like(drive)
        for _ in range(self.activations):
            total = drive + h @ self.w_rec_t if self.recurrent else drive
            h = _apply_activation(bias + resp * total, codes)
        idx = np.where(self.has_output, self.out_index, 0)
        out = np.take_along_axis(h, idx[:, None, :].repeat(u.shape[0], axis=1), axis=2)
        return np.where(self.has_output[:, None, :], out, 0.0)

    def policy(self, index: int) -> Callable[[np.ndarray], np.ndarray]:
        """Controller ``index`` step by step (flushed each step, so closed loop is the same net)."""

        def act(x: np.ndarray) -> np.ndarray:
            x = np.asarray(x, dtype=float).reshape(-1)
            if x.shape[0] != self.n_inputs:
                raise ValueError(f"neat policy: {x.shape[0]} inputs for a network with {self.n_inputs} "
                                 "(the learner's n_inputs must be morphdev.learner.input_size)")
            return self._one(index, x[None, :])[0]

        return act

    def _one(self, index: int, inputs: np.ndarray) -> np.ndarray:
        sub = NeatCandidates.__new__(NeatCandidates)
        sub.__dict__.update(self.__dict__)
        for name in ("w_in", "w_rec", "w_rec_t", "bias", "response", "codes", "out_index", "has_output"):
            setattr(sub, name, getattr(self, name)[index : index + 1])
        return sub.outputs(inputs)[0]
