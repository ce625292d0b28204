"""Where the RRT caging planner samples: strategies beside its one search core
(rrt_caging_planner.py). Each has ``sample(tree, rng, guidance)``, the configuration (n, 2)
to extend the tree towards; every edge towards it passes the core's one admission test,
whichever sampler chose it. They read the current search's state from the planner (its
fixed herders, formation diameter, exploration band, clearance grid).

* :class:`PaperSampler`: Algorithm 4 as published.
* :class:`GuidedSampler` (ours): with probability ``guidance`` a cage ahead of the most
  advanced node along the flock's guidance path, or reshaped where the flock is; else
  the paper's sample.
"""
from __future__ import annotations

import math

import numpy as np

from herding_planner.planning.guidance import GuidancePath
from herding_planner.planning.rrt_tree import SearchTree


class PaperSampler:
    def __init__(self, planner):
        self.planner = planner

    def sample(self, tree: SearchTree, rng) -> np.ndarray:
        """Algorithm 4: a random tree node, randomly translated or perturbed."""
        p = self.planner
        k = int(rng.integers(tree.size))                       # RandomFromTree
        c = tree.configs[k]
        if rng.random() < 0.5:                                 # RandomTranslation
            phi = rng.uniform(0, 2 * np.pi)
            return c + rng.uniform(0, p.translation) * np.array([math.cos(phi), math.sin(phi)])
        phi = rng.uniform(0, 2 * np.pi, len(c))                # RandomPerturbation
        r = rng.uniform(0, tree.margin[k] / 2.0, len(c))
        return c + r[:, None] * np.c_[np.cos(phi), np.sin(phi)]

    def choose(self, tree: SearchTree, rng, guidance: float) -> np.ndarray:
        return self.sample(tree, rng)


class GuidedSampler:
    def __init__(self, planner, path: GuidancePath):
        self.planner, self.path = planner, path
        self.paper = PaperSampler(planner)

    def choose(self, tree: SearchTree, rng, guidance: float) -> np.ndarray:
        """The guided sample with probability ``guidance``, else the paper's."""
        if rng.random() < guidance:
            return self._cage_ahead(tree, rng)
        return self.paper.sample(tree, rng)

    def _smallest_cage_radius(self, sheep: np.ndarray, n: int) -> float:
        """The smallest regular n-gon about the flock worth sampling: a little margin left,
        and neighbouring herders at least two robot radii apart."""
        p = self.planner
        spread = float(np.max(np.linalg.norm(sheep - sheep.mean(axis=0), axis=1)))
        return max((spread + 0.02 * p.diameter) / (1.0 - math.sin(math.pi / n)),
                   1.05 * p.workspace.robot_radius / math.sin(math.pi / n))

    def _cage_ahead(self, tree: SearchTree, rng) -> np.ndarray:
        p, path = self.planner, self.path
        size = tree.size
        best = float(tree.progress[:size].max())
        if rng.random() < 0.6:
            k = int(np.flatnonzero(tree.progress[:size] >= best - 1e-9)[-1])
        else:  # a node from the advancing band, so the search can back off a dead end
            band = np.flatnonzero(tree.progress[:size] >= best - p.band)
            k = int(rng.choice(band))
        # Fixed herders (failed, standing in the cage) keep their places; the cage shape
        # is drawn for the others.
        free = ~p.fixed_herders
        full = tree.configs[k]
        c = full[free]
        flock = tree.sheep[k].mean(axis=0)
        # Reshape where the flock is (a wider cage takes longer steps; when releasing, close
        # the cage about the flock inside the fixed herders) ...
        if p.releasing or rng.random() < 0.3:
            centre = flock
        else:                    # ... or move on along the path
            centre, _, _ = path.at(tree.progress[k] + rng.uniform(0.2, 1.0) * p.diameter)
        n = len(c)
        if p.releasing or rng.random() < 0.6:
            # The widest cage that fits here: a regular polygon about the flock (for a
            # given nearest-herder distance the round cage has the shortest chain), as
            # large as the start formation where there is room, smaller in a passage,
            # herders in their current cyclic order, turned a little at random.
            angles = np.arctan2(c[:, 1] - flock[1], c[:, 0] - flock[0])
            slots = np.empty(n)
            slots[np.argsort(angles)] = 2 * np.pi * np.arange(n) / n
            phase = np.angle(np.mean(np.exp(1j * (angles - slots)))) + rng.normal(0.0, 0.15)
            smallest = self._smallest_cage_radius(tree.sheep[k], n)
            room = 0.9 * float(p.grid.clearance_at(centre)[0])
            if p.fixed_herders.any():
                # A standing (failed) herder inside the ring would stand between the
                # others and the flock: draw the ring inside it, so the cage can close
                # in front of it and leave it behind.
                room = min(room, 0.9 * float(np.linalg.norm(full[p.fixed_herders] - centre, axis=1).min()))
            radius = float(np.clip(room, smallest, 0.5 * p.diameter))
            rel = radius * np.c_[np.cos(slots + phase), np.sin(slots + phase)]
        else:  # or the node's own shape, carried along
            rel = c - flock
        # Herders still without room are pulled in towards the flock.
        scale = np.ones(n)
        room = 0.5 * p.grid.resolution + 1e-9
        for _ in range(8):
            tight = p.grid.clearance_at(centre + rel * scale[:, None]) < room
            if not tight.any():
                break
            scale[tight] *= 0.8
        sample = full.copy()
        sample[free] = centre + rel * scale[:, None]
        return sample
