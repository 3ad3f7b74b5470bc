"""Many-sensor placement ([P] "Designing a many-sensor perception system").

Modules, in pipeline order:

- :mod:`placement.config` — validated configuration (``default_config.json``: exclusions, manual
  candidates, angle bounds, sphere sample, end-effectors, tasks).
- :mod:`placement.candidates` — candidate mounts from link bounding-box faces.
- :mod:`placement.symmetry` — parent map and rotation multipliers from mirror planes.
- :mod:`placement.motion`, :mod:`placement.task_library`, :mod:`placement.tasks` — our motion
  generator, the shipped task files (``tasks/*.json``) and the task-file format.
- :mod:`placement.coverage` (+ :mod:`placement.fov`) — vectorised spherical and task coverage;
  :mod:`placement.reference` — the naive evaluator it is checked against.
- :mod:`placement.problem`, :mod:`placement.optimize`, :mod:`placement.runs` — objective (2),
  NSGA-II with checkpoint/resume, runs on disk.
- :mod:`placement.select`, :mod:`placement.pipeline`, :mod:`placement.cli` — fronts, picking a
  design by sensor count, design files (:mod:`envs.design`); ``python -m placement``.
- :mod:`placement.baselines` — [P] Fig. 5 designs on our robot; :mod:`placement.plotting`.
"""

from envs.kernel_cache import refresh_kernel_cache

refresh_kernel_cache()  # the kernels' numba cache must match their sources
