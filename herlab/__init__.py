"""herlab: Hydra-configured experiments and ablations for hindsight experience replay."""

import os

# Acting multiplies a handful of states by the actor's weights in numpy (herlab.speed.NumpyMLP), and numpy's OpenBLAS
# splits each such small product over every core. With other work on the cores its threads wait on one another: a
# 16 x 256 by 256 x 256 product took 166 us that way and 28 us on one thread, two campaign runs on the two cores
# (`python benchmarks/throughput.py --blas` measures whole runs). The gradient steps run in torch (MKL, OpenMP,
# `torch_threads`), which this leaves alone, and OpenBLAS splits a product into blocks of its output, so results do
# not change (tested). OpenBLAS reads this when numpy loads: herlab sets it on import unless it is set already; a
# script that imports numpy before herlab sets it itself.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

__version__ = "0.1.0"
