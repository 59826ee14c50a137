"""``device``: where a learner's networks, optimizers and batches live."""

from __future__ import annotations

import torch as th

from herlab.config import require

CPU = th.device("cpu")
DEVICES = ("auto", "cpu", "cuda")


def resolve_device(name: str) -> th.device:
    """``auto``: CUDA when torch sees a GPU, else the CPU; ``cpu``; ``cuda`` or ``cuda:N``."""
    if name == "auto":
        return th.device("cuda") if th.cuda.is_available() else CPU
    return th.device(name)


def check_device(name: str) -> None:
    """Refuse a device this machine cannot train on, before any work starts."""
    require(name in DEVICES or (name.startswith("cuda:") and name[5:].isdigit()), "device", name,
            "auto, cpu, cuda or cuda:N")
    if name.startswith("cuda"):
        require(th.cuda.is_available(), "device", name, "auto or cpu: torch sees no CUDA device on this machine")
        index = int(name[5:]) if ":" in name else 0
        require(index < th.cuda.device_count(), "device", name,
                f"a GPU index below {th.cuda.device_count()}, the GPUs torch sees")
