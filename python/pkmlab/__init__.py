"""pkmlab: dynamics and robust control of parallel kinematic machines.

The machines of pkmlab's registry, closed-loop runs, Table 2, Monte-Carlo studies and pictures of
the mechanisms, over the same C++ code as the ``pkmlab`` program (the GIL is released while it
runs). Errors are raised as :class:`pkmlab.Error` (and its subclasses ConfigError,
ParameterError, KinematicsError) with the program's messages.

    import pkmlab
    m = pkmlab.Machine("prc3")                      # the 3-PRC of Li & Xu (2009), Table 1
    q, J = m.ik([0, 0.30, 0]), m.jacobian([0, 0.30, 0])
    M, C, G = m.task_space_dynamics([0, 0.30, 0], [0.1, 0, 0])
    run = pkmlab.simulate("experiments/configs/simulate_pbrc.toml")
    print(run["metrics"]["e_max_mm"], run["e"].shape)
    rows = pkmlab.table2("experiments/configs/table2.toml")
    mc = pkmlab.montecarlo("experiments/configs/montecarlo_default.toml", trials=20)
    pkmlab.draw("experiments/configs/delta.toml", trajectory=True, out="pictures")
"""

from ._core import (  # noqa: F401
    ConfigError,
    Error,
    KinematicsError,
    Machine,
    ParameterError,
    draw,
    machine_types,
    montecarlo,
    montecarlo_study,
    simulate,
    table2,
    version,
)

__all__ = [
    "ConfigError",
    "Error",
    "KinematicsError",
    "Machine",
    "ParameterError",
    "draw",
    "machine_types",
    "montecarlo",
    "montecarlo_study",
    "simulate",
    "table2",
    "version",
]
