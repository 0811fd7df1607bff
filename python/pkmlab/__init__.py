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

A Machine's quantities are sized by the machine: a pose has ``m.npose`` numbers (the 3-DOF
machines: the point x, y, z; the hexapod, R^3 x SO(3): x, y, z, then the unit quaternion
w, x, y, z, normalised on the way in), velocities, accelerations and task-space forces ``m.nv``
(the hexapod: the world twist (p_dot, omega)), joint vectors ``m.nq``. ``m.step(p, dx)`` and
``m.difference(to, from_)`` are the task space's group operations (p + dx and to - from for
R^3), for finite differences on the group; ``m.pose_from_file`` / ``m.pose_to_file`` convert
to and from the coordinates files give (x, y, z, roll, pitch, yaw in deg for the hexapod):

    h = pkmlab.Machine("hexapod")
    p = h.pose_from_file([0, 0, 0.39, 0, 0, 10])    # 10 deg of yaw
    J = h.jacobian(p)                               # 6 x 6, columns along the twist
    dq = h.ik(h.step(p, [0, 0, 0, 0, 0, 1e-6])) - h.ik(p)   # ~ J[:, 5] * 1e-6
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
