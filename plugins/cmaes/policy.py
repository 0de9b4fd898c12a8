"""The torch policy of the CMA-ES learner and its batched forward over a whole population.

A policy is described by plain data (its *architecture* dict) and a flat parameter vector;
:class:`PolicyBatch` evaluates P parameter vectors, each through the layers of one module
built on the meta device (it holds no weights) with its own parameter row, so a policy's
outputs do not depend on the batch it is evaluated in.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np
import torch
from torch import nn

ACTIVATIONS = {"tanh": nn.Tanh, "relu": nn.ReLU, "sigmoid": nn.Sigmoid}
DTYPES = {"float32": torch.float32, "float64": torch.float64}


def architecture(config: Any, n_inputs: int, n_outputs: int) -> dict:
    """The plain-data description of the policy a config asks for (stored in best.json)."""
    return {
        "kind": "mlp",
        "n_inputs": int(n_inputs),
        "n_outputs": int(n_outputs),
        "hidden": [int(h) for h in config.hidden],
        "activation": str(config.activation),
        "features": str(config.features),
        "harmonics": int(config.harmonics),
        "feature_frequency": float(config.feature_frequency),
        "closed_loop": bool(getattr(config, "closed_loop", False)),
    }


def n_features(arch: dict) -> int:
    extra = 2 * arch["harmonics"] if arch["features"] == "harmonics" else 0
    return arch["n_inputs"] + extra


def features(arch: dict, inputs: torch.Tensor) -> torch.Tensor:
    """Policy inputs from the episode's inputs [K, I] (row k = control step k): [K, F].

    ``harmonics`` appends sin(h w k) and cos(h w k), h = 1..H: richer functions of time for an
    open-loop gait, still computed from the control-step index alone.
    """
    if arch["features"] == "inputs":
        return inputs
    k = torch.arange(inputs.shape[0], dtype=inputs.dtype, device=inputs.device)
    h = torch.arange(1, arch["harmonics"] + 1, dtype=inputs.dtype, device=inputs.device)
    phase = arch["feature_frequency"] * k[:, None] * h[None, :]
    return torch.cat([inputs, torch.sin(phase), torch.cos(phase)], dim=1)


def build_module(arch: dict) -> nn.Module:
    """The MLP: features -> hidden layers -> outputs squashed to [0, 1] by a sigmoid."""
    layers: list[nn.Module] = []
    width = n_features(arch)
    for h in arch["hidden"]:
        layers += [nn.Linear(width, h), ACTIVATIONS[arch["activation"]]()]
        width = h
    layers += [nn.Linear(width, arch["n_outputs"]), nn.Sigmoid()]
    return nn.Sequential(*layers)


def initial_vector(arch: dict, seed: int, init: str) -> np.ndarray:
    """The CMA-ES start mean: torch's default init drawn from ``seed``, or zeros.

    ``fork_rng`` keeps torch's global generator untouched, so the run's other users of
    torch see the same random stream whichever learner runs.
    """
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        module = build_module(arch).to(torch.float64)
    vec = nn.utils.parameters_to_vector(module.parameters()).detach().cpu().numpy()
    return np.zeros_like(vec) if init == "zeros" else vec


def empty_module(arch: dict, device: torch.device, dtype: torch.dtype) -> nn.Module:
    """The policy's module with uninitialised parameters: no draw from torch's generator."""
    with torch.device("meta"):
        module = build_module(arch)
    return module.to_empty(device=device).to(dtype)


class PolicyBatch:
    """P policies of one architecture, as a [P, D] parameter matrix on a torch device."""

    def __init__(self, arch: dict, params: np.ndarray, device: str = "cpu", dtype: str = "float64"):
        self.arch = arch
        self.device = torch.device(device)
        self.dtype = DTYPES[dtype]
        # the parameters come from `theta` at call time (`_call`), never from the module
        self.module = empty_module(arch, self.device, self.dtype)
        self.names = [n for n, _ in self.module.named_parameters()]
        self.shapes = [tuple(p.shape) for _, p in self.module.named_parameters()]
        self.size_per = sum(math.prod(s) for s in self.shapes)
        params = np.atleast_2d(np.asarray(params, dtype=float))
        if params.shape[1] != self.size_per:
            raise ValueError(f"parameter vectors of length {params.shape[1]}; the policy has {self.size_per}")
        self.theta = torch.as_tensor(params, dtype=self.dtype, device=self.device)

    @property
    def size(self) -> int:
        return int(self.theta.shape[0])

    def _unflatten(self, theta: torch.Tensor) -> dict[str, torch.Tensor]:
        """Named parameter views of a [P, D] matrix: {name: [P, *shape]}."""
        out, offset = {}, 0
        for name, shape in zip(self.names, self.shapes):
            n = math.prod(shape)
            out[name] = theta[:, offset:offset + n].reshape(theta.shape[0], *shape)
            offset += n
        return out

    @torch.no_grad()
    def forward(self, inputs: np.ndarray) -> np.ndarray:
        """Outputs of every policy for inputs [K, I]: [P, K, A] in [0, 1].

        The module's layers applied to each policy's own parameter row, not one ``vmap`` over
        the batch: a batched matrix product may round differently from a single one on some
        CPUs (BLAS kernels chosen by shape), and a policy must give the same outputs whichever
        batch it was drawn in, or its replay (a batch of one) would not be the episode it was
        scored on. For MLPs this small the loop is also faster than ``vmap``.
        """
        x = features(self.arch, torch.as_tensor(np.asarray(inputs), dtype=self.dtype, device=self.device))
        rows = self._unflatten(self.theta)
        out = torch.stack([self._call({k: v[i] for k, v in rows.items()}, x) for i in range(self.size)])
        return out.to("cpu", torch.float64).numpy()

    @torch.no_grad()
    def forward_index(self, index: int, inputs: np.ndarray) -> np.ndarray:
        """Policy ``index`` alone for inputs [K, I]: [K, A] (a closed-loop policy's step).

        The same functional call as :meth:`forward` on the policy's own parameter row, so a
        policy gives the same outputs whichever batch it was drawn in (a replay's batch of one).
        """
        x = features(self.arch, torch.as_tensor(np.asarray(inputs), dtype=self.dtype, device=self.device))
        params = {k: v[0] for k, v in self._unflatten(self.theta[index:index + 1]).items()}
        return self._call(params, x).to("cpu", torch.float64).numpy()

    def _call(self, params: dict[str, torch.Tensor], x: torch.Tensor) -> torch.Tensor:
        """The module's forward with ``params`` ({"0.weight": ..., ...}) in place of its own:
        what ``torch.func.functional_call`` does, without its per-call cost of swapping the
        module's parameters in and out (the same ``F.linear`` calls, so the same numbers)."""
        for index, layer in enumerate(self.module):
            if isinstance(layer, nn.Linear):
                x = nn.functional.linear(x, params[f"{index}.weight"], params[f"{index}.bias"])
            else:
                x = layer(x)  # an activation: no parameters
        return x

    @torch.no_grad()
    def forward_one(self, index: int, inputs: np.ndarray) -> np.ndarray:
        """Policy ``index`` alone through the plain module (the reference for the batched path)."""
        module = empty_module(self.arch, self.device, self.dtype)
        nn.utils.vector_to_parameters(self.theta[index], module.parameters())
        x = features(self.arch, torch.as_tensor(np.asarray(inputs), dtype=self.dtype, device=self.device))
        return module(x).to("cpu", torch.float64).numpy()
