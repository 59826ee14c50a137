"""``python -m herlab``: train one run, or a sweep with ``-m``.

    python -m herlab                                   # DDPG + HER (future, k=4) on FetchReach, seed 0
    python -m herlab -m buffer=uniform,her seed=0,1    # one run folder per combination
"""

from __future__ import annotations

import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from herlab.config import ConfigError, register, to_config

CONF_DIR = Path(__file__).resolve().parent.parent / "conf"
if not (CONF_DIR / "config.yaml").exists():
    raise SystemExit(
        f"herlab: no config at {CONF_DIR}; install herlab from its repository with `pip install -e .`"
    )
register()


@hydra.main(version_base="1.3", config_path=str(CONF_DIR), config_name="config")
def main(cfg: DictConfig) -> float:
    try:
        config = to_config(cfg)
    except ConfigError as err:
        print(f"herlab: invalid config: {err}", file=sys.stderr)
        raise SystemExit(2) from None
    from herlab.trainer import train  # after validation: a bad config fails fast, before torch loads

    run_dir = Path(HydraConfig.get().runtime.output_dir)
    result = train(config, run_dir)
    print(f"final success rate: {result.final_success_rate:.3f}")
    print(f"run folder: {run_dir}")
    return result.final_success_rate


if __name__ == "__main__":
    main()
