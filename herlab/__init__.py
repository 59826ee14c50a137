"""herlab: Hydra-configured experiments and ablations for hindsight experience replay."""

__version__ = "0.1.0"
