"""
The planner's sheep prediction against the simulated flock it is made for.

Three sheep start as a triangle centred in a still hexagon of herders; the simulated flock
(herding_sheep_sim: wandering in herding phases, the paper's repulsion rule in the others)
runs 30 herding-repulsion cycles, the prediction (herding_planner.planning.sheep_prediction)
as many settling steps. The cage's margin for the flock where it stands is compared: a flock
the prediction kept centred would have 0.05-0.1 m more than the simulated one.
"""

from herding_common.phase import Phase
from herding_planner.caging.cage_verification import verify_cage
from herding_planner.planning.maps import map_from_spec
from herding_planner.planning.sheep_prediction import predict_sheep
from herding_sheep_sim.sheep_behaviours import Flock, FlockSettings
import numpy as np

DT = 0.05  # [s]
PHASE = 0.4  # [s] of herding, then as long of repulsion (t_R / t_H = 1)


def settled_margins(radius: float, seed: int) -> tuple[float, float, float]:
    """Return the margins [m] of the simulated, the predicted and the centred flock."""
    centre = np.array([3.0, 2.5])  # lab_empty: open floor
    angles = np.linspace(0, 2 * np.pi, 6, endpoint=False)
    herders = centre + radius * np.c_[np.cos(angles), np.sin(angles)]
    turns = np.linspace(0, 2 * np.pi, 3, endpoint=False) + seed
    start = centre + 0.174 * np.c_[np.cos(turns), np.sin(turns)]  # 0.3 m apart
    settings = FlockSettings()
    flock = Flock(['s0', 's1', 's2'], ['wander'], map_from_spec('lab_empty'), settings, seed)
    simulated, time = start.copy(), 0.0
    for _ in range(30):
        for phase in (Phase.HERDING, Phase.REPULSION):
            for _ in range(round(PHASE / DT)):
                simulated = simulated + DT * flock.velocities(phase, simulated, herders, time, DT)
                time += DT
    predicted = start.copy()
    for _ in range(30):
        predicted = predict_sheep(predicted, herders, herders, 0.15, settings.spacing)
    assert np.all(
        np.linalg.norm(predicted[:, None] - predicted[None], axis=-1)[np.triu_indices(3, 1)]
        >= settings.spacing - 1e-6
    ), predicted
    return tuple(
        verify_cage(herders, flock_positions).min_margin
        for flock_positions in (simulated, predicted, start)
    )


def test_the_predicted_flock_settles_where_the_simulated_one_does():
    cases = [settled_margins(radius, seed) for radius in (0.75, 0.9) for seed in range(4)]
    simulated, predicted, centred = np.array(cases).T
    assert np.mean(np.abs(predicted - simulated)) < 0.04, cases
    assert np.mean(np.abs(predicted - simulated)) < np.mean(np.abs(centred - simulated)), cases
    # The simulated flock does not stay centred: the margin a centred flock would give
    # is an overestimate, which the prediction must not repeat.
    assert np.all(centred > simulated) and np.mean(predicted) < np.mean(centred) - 0.04, cases
