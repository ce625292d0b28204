"""
Start formations of the paper's benchmark set-up (its authors' "statistics mode").

With the sheep we add to them (their code had none).

n herders drawn uniformly in the box x in [20, 50], y in [-50, -20], kept only if
they cage a sheep, scaled about their centroid to diameter 10 (largest distance
between two herders) and kept only if every herder is then in free space, no two
robots overlap and no obstacle reaches into the formation (our addition: a cage with a
wall through it would split the flock's room, and the authors' formations had no
sheep to say where the room is). The sheep go where the cage holds them best: the
first at the point of largest margin among candidates inside the formation, the next
three 1 unit from it, 120 degrees apart, further ones on rings 1.5, 2, ... units out,
all caged and in free space.
"""

from herding_planner.caging.cage_verification import verify_cage
from herding_planner.planning.maps import HerdingMap
from herding_planner.planning.team_motion import robots_apart
import numpy as np
import shapely
from shapely.geometry import MultiPoint

BOX_X, BOX_Y, DIAMETER = (20.0, 50.0), (-50.0, -20.0), 10.0


def random_start(
    herding_map: HerdingMap, n: int, sheep_count: int, rng: np.random.Generator, tries: int = 50000
):
    obstacles = (
        shapely.union_all(herding_map.workspace.obstacles)
        if herding_map.workspace.obstacles
        else None
    )
    for _ in range(tries):
        herders = np.c_[rng.uniform(*BOX_X, n), rng.uniform(*BOX_Y, n)]
        centre = herders.mean(axis=0)
        span = np.max(np.linalg.norm(herders[:, None] - herders[None], axis=-1))
        herders = centre + (herders - centre) * (DIAMETER / span)
        if not herding_map.workspace.points_free(herders).all():
            continue
        if obstacles is not None and shapely.intersects(
            MultiPoint(herders).convex_hull, obstacles
        ):
            continue
        if not robots_apart(herders, herding_map.workspace.robot_radius):
            continue
        # Candidate sheep spots: a grid over the formation's bounding box.
        lo, hi = herders.min(axis=0), herders.max(axis=0)
        gx, gy = np.meshgrid(np.linspace(lo[0], hi[0], 11), np.linspace(lo[1], hi[1], 11))
        spots = np.c_[gx.ravel(), gy.ravel()]
        spots = spots[herding_map.workspace.points_free(spots)]  # sheep stand in free space too
        if not len(spots):
            continue
        report = verify_cage(herders, spots)
        margins = np.array([s.margin if s.caged else -np.inf for s in report.sheep])
        if not np.isfinite(margins.max()) or margins.max() < 0.05 * DIAMETER:
            continue
        first = spots[int(np.argmax(margins))]
        # The others 1 unit (0.1 d) from the first, 120 degrees apart, then on wider rings
        # (turned by 60 degrees each); the pattern turned until every sheep is caged and free.
        ring = np.arange(sheep_count - 1) // 3
        for turn in np.linspace(0.0, 2.0 * np.pi, 12, endpoint=False):
            angles = turn + np.arange(sheep_count - 1) * 2.0 * np.pi / 3.0 + ring * np.pi / 3.0
            others = (
                first
                + 0.1
                * DIAMETER
                * (1.0 + 0.5 * ring)[:, None]
                * np.c_[np.cos(angles), np.sin(angles)]
            )
            sheep = np.vstack([first[None, :], others])
            if (
                herding_map.workspace.points_free(sheep).all()
                and verify_cage(herders, sheep).all_caged
            ):
                return herders, sheep
    raise RuntimeError(f'no caging start formation of {n} herders found in {tries} tries')
