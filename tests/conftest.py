"""Shared helpers: compose herlab's config the way `python -m herlab` does, and run the CLI."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from typing import Dict, List, Optional

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra

from herlab.config import Config, register, to_config
from herlab.validation import validate

REPO = Path(__file__).resolve().parent.parent
CONF = REPO / "conf"
GROUPS = ("algo", "buffer", "strategy", "noise", "env", "budget", "logger")

register()


def compose_cfg(overrides: List[str] = ()):
    """The DictConfig `python -m herlab OVERRIDES` would see."""
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose(config_name="config", overrides=list(overrides))


def typed_cfg(overrides: List[str] = ()) -> Config:
    """The validated typed config of those overrides."""
    config = to_config(compose_cfg(overrides))
    validate(config)
    return config


@pytest.fixture
def native_bfloat16_cpu(monkeypatch):
    """A CPU with native bfloat16 (AVX512-BF16), whatever this machine has: configs that name
    algo.precision=bfloat16 (campaign lines, the 8-worker presets) compose and validate alike on every machine,
    where a real run of them is refused on a CPU without it (herlab.precision)."""
    import herlab.precision

    monkeypatch.setattr(herlab.precision, "cpu_flags", lambda: {"avx2", "avx512f", "avx512_bf16"})


def group_options(group: str) -> List[str]:
    return sorted(p.stem for p in (CONF / group).glob("*.yaml"))


def run_cli(args: List[str], cwd: Path, timeout: float = 300, env: Optional[Dict[str, str]] = None
            ) -> subprocess.CompletedProcess:
    """Run `python -m herlab ARGS` in ``cwd``, one torch thread, no progress bar; ``env``: more environment
    variables for it."""
    env = dict(os.environ, OMP_NUM_THREADS="1", HYDRA_FULL_ERROR="0", **(env or {}))
    return subprocess.run(
        [sys.executable, "-m", "herlab", *args, "progress=false"],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def epochs_written(metrics: Path) -> List[int]:
    """The epochs of a run's metrics.csv rows written whole, while the run may still be writing the next one."""
    lines = metrics.read_text().split("\n")[1:-1] if metrics.exists() else []
    return [int(line.split(",")[0]) for line in lines]


@pytest.fixture
def tiny_reach() -> List[str]:
    return ["budget=tiny", "env=fetch_reach", "progress=false"]
