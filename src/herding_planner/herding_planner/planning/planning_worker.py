"""
What the forkserver of the planning processes loads before it forks any (background_planning.py).

The planner's modules and its compiled kernels, from numba's cache, so that no planning attempt
pays for loading or compiling them.
"""

from herding_planner.jit import warm_up_kernels
from herding_planner.planning import background_planning  # noqa: F401  (the attempts' code)

warm_up_kernels()
