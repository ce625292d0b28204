"""
The cage-acquisition scenario of the paper's Fig. 7 and Table 1, as we set it up.

The paper gives the field (8 m x 5 m), the team (8 standby herders), v_r = 0.2 m/s
and the sheep counts and speed ratios, but not where everyone stands nor d_CSM. We
chose: the standby herders stand around the field about 0.5 m from its edges (four
corners and four edge midpoints, as in Fig. 7), the sheep stand near the middle of
the field, one at the centre, two 0.8 m apart or three on a triangle of side 0.8 m
about it, and the cage safety margin is d_CSM = 0.1 m. The herders
are discs of radius 0.12 m (the paper's robots) that must stay inside the field.
"""

from herding_planner.planning.workspace import Workspace
import numpy as np

FIELD = Workspace.rectangle(0.0, 0.0, 8.0, 5.0, robot_radius=0.12)
HERDER_SPEED = 0.2  # v_r [m/s]
SAFETY_MARGIN = 0.1  # d_CSM [m]
STANDBY_HERDERS = np.array(
    [
        [0.5, 0.5],
        [4.0, 0.4],
        [7.5, 0.5],
        [7.6, 2.5],
        [7.5, 4.5],
        [4.0, 4.6],
        [0.5, 4.5],
        [0.4, 2.5],
    ]
)
CENTRE = np.array([4.0, 2.5])


def sheep_layout(count: int, spread: float = 0.8) -> np.ndarray:
    """
    Place 1 sheep at the centre, 2 a distance ``spread`` apart, or 3 on a triangle.

    The triangle's side is ``spread``.
    """
    if count == 1:
        return CENTRE[None, :].copy()
    angles = np.pi / 2 + 2 * np.pi * np.arange(count) / count
    radius = spread / 2 if count == 2 else spread / np.sqrt(3)
    return CENTRE + radius * np.c_[np.cos(angles), np.sin(angles)]


def random_sheep(count: int, rng: np.random.Generator, spread: float = 0.8) -> np.ndarray:
    """Sheep placed at random within a small range of the centre (paper's Fig. 8)."""
    return CENTRE + rng.uniform(-spread / 2, spread / 2, (count, 2))
