"""
The RRT caging planner's search loop (paper Algorithm 4), compiled with numba.

One call runs up to a batch of iterations: sample (rrt_samplers.py), find the nearest
tree node (compiled_tree.py), extend towards the sample (compiled_extension.py). While
the flock makes no headway the search explores more (fewer guided samples) and from a
wider band of the tree. The caller (rrt_caging_planner.py) checks its time limit
between batches, confirms a node that may be in the goal, and draws each batch's
random numbers from its numpy generator, so a seed and a node budget give one tree.
"""

from __future__ import annotations

from herding_planner.jit import njit
from herding_planner.planning import rrt_samplers as samplers
from herding_planner.planning.compiled_extension import extend
from herding_planner.planning.compiled_tree import nearest_filed
import numpy as np

# The search's running state, kept by the caller between batches.
ITERATIONS, BEST_PROGRESS, IMPROVED_AT = range(3)
STALL = 300.0  # iterations without headway after which the search widens


@njit
def grow(
    configs,
    sheep,
    parent,
    margins,
    progress,
    heads,
    following,
    bucket_shape,
    size,
    max_nodes,
    state,
    sample_uniforms,
    sample_normals,
    step_uniforms,
    directions_drawn,
    magnitudes_drawn,
    guided,
    fixed,
    walls,
    safe_grid,
    away,
    wall_near,
    clearance,
    path_points,
    path_arclength,
    progress_kind,
    goal_edges,
    goal_kind,
    params,
    sampling,
):
    """
    Run up to len(sample_uniforms) iterations.

    Returns (tree size, a node that may be in the goal or -1).
    """
    sampling = sampling.copy()
    guidance = sampling[samplers.GUIDANCE]
    diameter = sampling[samplers.DIAMETER]
    for b in range(sample_uniforms.shape[0]):
        if size >= max_nodes:
            break
        state[ITERATIONS] += 1
        stalled = state[ITERATIONS] - state[IMPROVED_AT]
        sampling[samplers.GUIDANCE] = guidance if stalled < STALL else 0.5 * guidance
        sampling[samplers.BAND] = diameter * (1.0 + stalled / STALL)
        if guided:
            c_rand = samplers.guided_sample(
                configs,
                sheep,
                margins,
                progress,
                size,
                fixed,
                clearance,
                path_points,
                path_arclength,
                sample_uniforms[b],
                sample_normals[b],
                sampling,
            )
        else:
            c_rand = samplers.paper_sample(configs, margins, size, sample_uniforms[b], sampling)
        near, _ = nearest_filed(heads, following, bucket_shape, configs, c_rand)
        first = size
        size, goal = extend(
            configs,
            sheep,
            parent,
            margins,
            progress,
            heads,
            following,
            bucket_shape,
            size,
            near,
            c_rand,
            step_uniforms[b],
            directions_drawn[b],
            magnitudes_drawn[b],
            fixed,
            walls,
            safe_grid,
            away,
            wall_near,
            path_points,
            path_arclength,
            progress_kind,
            goal_edges,
            goal_kind,
            params,
        )
        for k in range(first, size):
            if progress[k] > state[BEST_PROGRESS] + 1e-9:
                state[BEST_PROGRESS], state[IMPROVED_AT] = progress[k], state[ITERATIONS]
        if goal >= 0:
            return size, goal
    return size, -1


KERNELS = (grow,)


def warm_up() -> None:
    """Compile (or load from numba's cache) this module's kernel (both samplers)."""
    from herding_planner.planning import compiled_extension as x

    n, m, connect, batch = 4, 1, 2, 2
    angles = np.arange(n) * np.pi / 2
    configs, sheep = np.zeros((16, n, 2)), np.zeros((16, m, 2))
    configs[0], sheep[0] = np.c_[np.cos(angles), np.sin(angles)], 0.1
    margins = np.full(16, 0.5)
    params = np.zeros(x.PARAMS)
    params[x.RHO], params[x.DIRECTIONS], params[x.MAGNITUDES], params[x.STEP_FRACTION] = (
        0.05,
        16,
        4,
        0.9,
    )
    params[x.RADIUS], params[x.RESOLUTION], params[x.SLIDE] = 0.1, 0.1, 1.0
    sampling = np.zeros(samplers.SETTINGS)
    sampling[samplers.DIAMETER], sampling[samplers.RESOLUTION], sampling[samplers.GUIDANCE] = (
        2.0,
        0.1,
        0.7,
    )
    for guided in (True, False):
        heads, following = np.full(4, -1, np.int64), np.full(16, -1, np.int64)
        grow(
            configs,
            sheep,
            np.zeros(16, np.int64),
            margins,
            np.zeros(16),
            heads,
            following,
            np.array([-2.0, -2.0, 2.0, 2.0, 2.0]),
            1,
            10,
            np.zeros(3),
            np.full((batch, samplers.draws_per_sample(n)), 0.5),
            np.zeros(batch),
            np.zeros((batch, connect)),
            np.zeros((batch, connect, n), np.int64),
            np.zeros((batch, connect, n), np.int64),
            guided,
            np.zeros(n, np.bool_),
            np.array([[3.0, -3.0, 3.0, 3.0]]),
            np.ones((4, 4)),
            np.zeros((4, 4, 2)),
            np.ones((4, 4)),
            np.ones((4, 4)),
            np.array([[0.0, 0.0], [1.0, 0.0]]),
            np.array([0.0, 1.0]),
            x.PATH_PROGRESS,
            np.array([[5.0, 5.0, 6.0, 5.0]]),
            x.GOAL_SHEEP,
            params,
            sampling,
        )
