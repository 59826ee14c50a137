"""``algo.precision``: float32, or bfloat16 in the hidden layers only, refused where the CPU has no native bfloat16."""

from __future__ import annotations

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


def forward(net: th.nn.Sequential, x: th.Tensor, precision: str) -> th.Tensor:
    """``net(x)`` in float32, or with ``bfloat16`` its hidden layers' matmuls autocast to bfloat16 and its output
    layer (the last ``Linear`` and what follows it) in float32: Q values, TD targets and errors, priorities and the
    actor's output keep float32 resolution (a bfloat16 head would round Q = -20 to steps of 0.125)."""
    if precision != "bfloat16":
        return net(x)
    head = max(i for i, layer in enumerate(net) if isinstance(layer, th.nn.Linear))
    h = x
    with th.autocast(x.device.type, dtype=th.bfloat16):
        for layer in net[:head]:
            h = layer(h)
    h = h.float()
    for layer in net[head:]:
        h = layer(h)
    return h
