"""``algo.precision``: float32, or bfloat16 in the hidden layers only, refused where the CPU has no native bfloat16."""

from __future__ import annotations

from typing import Optional

import torch as th

from herlab.config import require
from herlab.device import resolve_device


PRECISIONS = ("float32", "bfloat16")


def cpu_flags() -> set:
    """The CPU's feature flags as Linux lists them (/proc/cpuinfo); empty where that file is not there."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("flags"):
                    return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return set()


def native_bfloat16() -> bool:
    """Whether this CPU computes bfloat16 matmuls in hardware (AMX or AVX512-BF16). Without them torch emulates
    bfloat16, measured here (AVX2 only) 12-36x slower than float32."""
    return bool(cpu_flags() & {"amx_bf16", "avx512_bf16"})


def check_precision(precision: str, device: str) -> None:
    """Refuse a precision this machine would run far slower than float32, before any work starts."""
    require(precision in PRECISIONS, "algo.precision", precision, f"one of {list(PRECISIONS)}")
    if precision == "bfloat16" and resolve_device(device).type == "cpu":
        require(native_bfloat16(), "algo.precision", precision,
                f"'float32' on this CPU: it has no native bfloat16 (no AMX or AVX512-BF16; torch's CPU capability "
                f"{th.backends.cpu.get_cpu_capability()}), where bfloat16 matmuls run 12-36x slower than float32")


# torch's oneDNN matmul with a fused activation (the op inductor emits for a Linear and what follows it), where
# this torch build has oneDNN: herlab's CPU path for every Linear of a train step (:func:`forward`).
ONEDNN = th.backends.mkldnn.is_available() and hasattr(th.ops.mkldnn, "_linear_pointwise")


def _onednn_linear(x: th.Tensor, weight: th.Tensor, bias: Optional[th.Tensor], activation: str = "none") -> th.Tensor:
    """activation(x W^T + b) by oneDNN; ``x`` and ``weight`` may be transposed views (oneDNN reads the strides)."""
    return th.ops.mkldnn._linear_pointwise(x, weight, bias, activation, [], "")


def _matmul(a: th.Tensor, b: th.Tensor) -> th.Tensor:
    """a @ b: float32 by oneDNN through :func:`_onednn_linear` (torch's own float32 matmul is MKL's), except over
    a handful of terms (an output layer's gradient, 2048 x 1 by 1 x 256: 0.5 ms there, 0.04 ms by torch);
    bfloat16 by torch, which sends it to oneDNN itself (and there, measured, faster for transposed operands)."""
    if a.dtype == th.float32 and a.shape[1] >= 16:
        return _onednn_linear(a, b.t(), None)
    return a @ b


class OneDNNLinear(th.autograd.Function):
    """y = x W^T + b, or relu(x W^T + b), with its forward and both backward matmuls by oneDNN, in ``x``'s dtype
    (float32, or bfloat16 with float32 weights cast for the call and their gradients cast back).

    Why: torch sends a float32 ``Linear`` on the CPU to MKL, which on AMD EPYC runs its AVX2 kernels: a
    2048 x 256 by 256 x 256 matmul took 3.2 ms there against 1.3 ms by oneDNN (AVX-512), on one thread. bfloat16
    already goes to oneDNN; fusing the ReLU into the matmul spares a pass over the activations, and casting inside
    spares autograd's copy nodes. Tests check values and gradients against ``torch.nn.functional.linear``.
    """

    @staticmethod
    def forward(ctx, x: th.Tensor, weight: th.Tensor, bias: Optional[th.Tensor], relu: bool) -> th.Tensor:
        w, b = weight.to(x.dtype), None if bias is None else bias.to(x.dtype)
        y = _onednn_linear(x, w, b, "relu" if relu else "none")
        ctx.relu = relu
        ctx.save_for_backward(x, w, y if relu else None)
        return y

    @staticmethod
    def backward(ctx, grad: th.Tensor):
        x, w, y = ctx.saved_tensors
        # a mean's gradient arrives as one value broadcast over the batch (stride 0), which oneDNN multiplies by
        # a slow path: 2 ms instead of 40 us for the critic head's 2048 x 1 by 1 x 256
        grad = grad.contiguous()
        if ctx.relu:
            grad = th.ops.aten.threshold_backward(grad, y, 0)  # relu' from its output: y > 0 where x W^T + b > 0
        grad_x = _matmul(grad, w) if ctx.needs_input_grad[0] else None  # dL/dx = g W
        grad_w = _matmul(grad.t(), x).float() if ctx.needs_input_grad[1] else None  # dL/dW = g^T x
        grad_b = grad.sum(0).float() if ctx.needs_input_grad[2] else None
        return grad_x, grad_w, grad_b, None


def forward(net: th.nn.Sequential, x: th.Tensor, precision: str) -> th.Tensor:
    """``net(x)`` in float32, or with ``bfloat16`` its hidden layers' matmuls in bfloat16 and its output layer (the
    last ``Linear`` and what follows it) in float32: Q values, TD targets and errors, priorities and the actor's
    output keep float32 resolution (a bfloat16 head would round Q = -20 to steps of 0.125).

    On a CPU every ``Linear`` (with the ``ReLU`` after it) runs as :class:`OneDNNLinear`; elsewhere, or without
    oneDNN, as torch's own layers, bfloat16 by autocast."""
    head = max(i for i, layer in enumerate(net) if isinstance(layer, th.nn.Linear))
    if not (ONEDNN and x.device.type == "cpu"):
        return _autocast_forward(net, x, precision, head)
    hidden = th.bfloat16 if precision == "bfloat16" else th.float32
    h, i = x, 0
    while i < len(net):
        layer = net[i]
        if isinstance(layer, th.nn.Linear):
            dtype = hidden if i < head else th.float32
            relu = i + 1 < len(net) and isinstance(net[i + 1], th.nn.ReLU)
            h = OneDNNLinear.apply(h.to(dtype), layer.weight, layer.bias, relu)
            i += 2 if relu else 1
        else:
            h = layer(h)
            i += 1
    return h


def _autocast_forward(net: th.nn.Sequential, x: th.Tensor, precision: str, head: int) -> th.Tensor:
    if precision != "bfloat16":
        return net(x)
    h = x
    with th.autocast(x.device.type, dtype=th.bfloat16):
        for layer in net[:head]:
            h = layer(h)
    h = h.float()
    for layer in net[head:]:
        h = layer(h)
    return h
