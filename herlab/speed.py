"""Speed helpers of the learners, each computing what the plain torch call computes (tests check it): numpy acting
on the policy's own parameters, Adam's step without ``Optimizer.step``'s bookkeeping, and one read-out of a
train() call's scalars."""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np
import torch as th
from torch.optim.adam import adam


class NumpyMLP:
    """A torch MLP (``Linear`` layers with ``ReLU``/``Tanh`` between them) evaluated by numpy on the parameters'
    own memory, for acting.

    Acting runs the policy on one row per env at every env step, where torch's per-op dispatch costs more than the
    arithmetic: inside a FetchPush run, 0.145 ms per step through SB3's actor against 0.046 ms here. The arrays are
    views of the parameters, so optimizer steps and in-place loads show through at once; they are rebuilt whenever
    a parameter or its storage is replaced.
    """

    ACTIVATIONS = {th.nn.ReLU: lambda h: np.maximum(h, 0.0, out=h), th.nn.Tanh: np.tanh}

    def __init__(self, net: th.nn.Sequential) -> None:
        for layer in net:
            if not isinstance(layer, th.nn.Linear) and type(layer) not in self.ACTIVATIONS:
                raise TypeError(f"NumpyMLP runs Linear, ReLU and Tanh layers, not {type(layer).__name__}")
        self.net = net
        self.linears = [layer for layer in net if isinstance(layer, th.nn.Linear)]
        self._storage: list = []
        self._layers: list = []

    @staticmethod
    def _linear(layer: th.nn.Linear) -> Callable[[np.ndarray], np.ndarray]:
        weight_t, bias = layer.weight.detach().numpy().T, layer.bias.detach().numpy()
        return lambda h: h @ weight_t + bias  # y = x W^T + b

    def __call__(self, x: np.ndarray) -> np.ndarray:
        # read through the layers each call, so that a replaced parameter object is noticed as well as new storage
        storage = [p.data_ptr() for layer in self.linears for p in (layer.weight, layer.bias)]
        if storage != self._storage:
            self._storage = storage
            self._layers = [
                self._linear(layer) if isinstance(layer, th.nn.Linear) else self.ACTIVATIONS[type(layer)]
                for layer in self.net
            ]
        h = x
        for layer in self._layers:
            h = layer(h)
        return h


def adam_step(optimizer: th.optim.Adam) -> None:
    """``optimizer.step()``, computed by torch's functional ``adam`` from the optimizer's own groups and state.

    ``Optimizer.step`` spends about 45 us a call on bookkeeping herlab needs none of (hooks, profiler records,
    re-checking every parameter's state); a gradient step makes two calls. The first step, which creates the
    state, goes through ``optimizer.step()`` itself.
    """
    groups = []
    for group in optimizer.param_groups:
        params = [p for p in group["params"] if p.grad is not None]
        states = [optimizer.state.get(p) for p in params]
        if not all(states):
            optimizer.step()
            return
        groups.append((group, params, states))
    for group, params, states in groups:
        beta1, beta2 = group["betas"]
        # decoupled_weight_decay is AdamW's switch, a keyword only newer torch versions have
        decoupled = {"decoupled_weight_decay": True} if group.get("decoupled_weight_decay") else {}
        with th.set_grad_enabled(group["differentiable"]):  # as step() does: the update is not part of a graph
            adam(
                params,
                [p.grad for p in params],
                [s["exp_avg"] for s in states],
                [s["exp_avg_sq"] for s in states],
                [s["max_exp_avg_sq"] for s in states] if group["amsgrad"] else [],
                [s["step"] for s in states],
                foreach=group["foreach"],
                capturable=group["capturable"],
                differentiable=group["differentiable"],
                fused=group["fused"],
                amsgrad=group["amsgrad"],
                beta1=beta1,
                beta2=beta2,
                lr=group["lr"],
                weight_decay=group["weight_decay"],
                eps=group["eps"],
                maximize=group["maximize"],
                **decoupled,
            )


def mean_of(values: Sequence[th.Tensor]) -> float:
    """The mean of a train() call's per-step scalars, read out once instead of one ``.item()`` per step."""
    return float(th.stack(values).double().mean()) if values else float("nan")
