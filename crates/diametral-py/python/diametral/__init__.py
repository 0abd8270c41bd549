"""diametral: simulate, check and design the locomotion of circular robots with N
equispaced diametral legs (Python bindings of the Rust library and CLI).

Quick start::

    import diametral
    cfg = diametral.preset("paper-sim1").replace({"gait.profile.rate_mps": 0.26})
    run = diametral.simulate(cfg)
    run.feasible, run.summary["outcome"]
    run.trajectory["center_z_m"], run.trajectory["center_y_m"]   # numpy arrays
    run.save("out")                        # the files `diametral simulate` writes
    grid = diametral.sweep(cfg, vary={"gait.theta0_deg": range(70, 80)})
    diametral.design.limits(cfg)

Numbers, verdicts and files are those of the CLI: the same Rust code computes them.
"""

from . import design
from ._config import Config, load, preset, presets
from ._native import ConfigError, InternalError, __version__
from ._run import Run, simulate
from ._sweep import SweepResult, sweep

__all__ = [
    "Config",
    "ConfigError",
    "InternalError",
    "Run",
    "SweepResult",
    "__version__",
    "design",
    "load",
    "preset",
    "presets",
    "simulate",
    "sweep",
]
