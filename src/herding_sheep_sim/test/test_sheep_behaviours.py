"""Sheep models, the world's integration and the mocap model, without ROS."""

import math

from herding_common.phase import Phase
from herding_planner.planning.maps import shipped_map
from herding_sheep_sim.mocap import MocapFault, MocapModel
from herding_sheep_sim.sheep_behaviours import (
    behaviour_class,
    Flock,
    HerdingBehaviour,
    repulsion_speed,
)
from herding_sheep_sim.world import Body, HERDER, SHEEP, World
from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

MAP = shipped_map('lab_empty')


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.tuples(st.floats(0.5, 7.5), st.floats(0.5, 4.5)), min_size=3, max_size=6),
    st.tuples(st.floats(0.5, 7.5), st.floats(0.5, 4.5)),
)
def test_repulsion_never_brings_a_sheep_nearer_to_its_nearest_herder(herders, sheep):
    herders, sheep = np.array(herders), np.array([sheep])
    flock = Flock(['s'], ['wander'], MAP)
    v = flock.velocities(Phase.REPULSION, sheep, herders, 0.0, 0.05)[0]
    before = np.hypot(*(herders - sheep[0]).T).min()
    after = np.hypot(*(herders - (sheep[0] + 0.05 * v)).T).min()
    assert after >= before - 1e-12
    assert np.hypot(*v) <= 0.2 + 1e-12


def test_between_two_equally_near_herders_the_sheep_moves_away_from_both():
    flock = Flock(['s'], ['wander'], MAP)
    herders = np.array([[3.0, 2.0], [5.0, 2.0], [4.0, 4.0]])
    v = flock.velocities(Phase.REPULSION, np.array([[4.0, 2.2]]), herders, 0.0, 0.05)[0]
    assert v[0] == pytest.approx(0.0, abs=1e-12) and v[1] > 0
    assert np.hypot(*v) == pytest.approx(repulsion_speed(math.hypot(1.0, 0.2), 0.2))


def test_herding_modes_respect_v_s_and_keep_the_sheep_apart():
    herders = np.array([[3.0, 2.5], [4.0, 3.5], [5.0, 2.5], [4.0, 1.5]])
    sheep = np.array([[4.0, 2.5], [4.29, 2.5]])
    for mode in ('wander', 'escape', 'away_from_goal'):
        flock = Flock(['a', 'b'], [mode], MAP, seed=3)
        for k in range(50):
            v = flock.velocities(Phase.HERDING, sheep, herders, 0.1 * k, 0.1)
            assert np.all(np.hypot(*v.T) <= 0.08 + 1e-12)
            after = sheep + 0.1 * v
            assert (
                np.hypot(*(after[0] - after[1]))
                >= min(0.3, np.hypot(*(sheep[0] - sheep[1]))) - 1e-12
            )


class Faster(HerdingBehaviour):
    """A plug-in that asks for more than v_s."""

    def velocity(self, view):
        return np.array([1.0, 0.0])


def test_a_plugged_in_behaviour_is_capped_at_v_s():
    assert behaviour_class(f'{__name__}:Faster') is Faster
    flock = Flock(['s'], [f'{__name__}:Faster'], MAP)
    v = flock.velocities(
        Phase.HERDING,
        np.array([[2.0, 2.5]]),
        np.array([[1.0, 2.5], [2.0, 3.5], [3.0, 2.5]]),
        0,
        0.1,
    )
    assert v[0] == pytest.approx([0.08, 0.0])
    with pytest.raises(ValueError, match='unknown sheep mode'):
        behaviour_class('grazing')
    with pytest.raises(ValueError, match='cannot load'):
        behaviour_class('no_such_module:Thing')


def test_world_turns_body_commands_by_the_yaw_and_blocks_collisions():
    world = World(
        MAP.workspace, [Body('h', HERDER, 2.0, 2.0, yaw=math.pi / 2), Body('s', SHEEP, 2.0, 2.3)]
    )
    for _ in range(100):
        world.command('h', 0.1, 0.0, 0.0, 'body')  # body forward = world +y: into the sheep
        world.step(0.01)
    h, s = world.bodies['h'], world.bodies['s']
    assert h.x == pytest.approx(2.0)
    assert 0.24 - 0.002 <= s.y - h.y <= 0.24 + 1e-9  # stopped at contact (two radii)
    assert 'not finite' in world.command('h', math.nan, 0.0, 0.0, 'body')
    world.step(0.6)  # commands time out: robots stop
    y = world.bodies['s'].y
    world.command('s', 0.0, 0.1, 0.0, 'world')
    for _ in range(80):  # 0.8 s; the command times out after 0.5 s
        world.step(0.01)
    assert world.bodies['s'].y == pytest.approx(y + 0.05, abs=0.0011)


def test_mocap_latency_dropout_and_faults():
    model = MocapModel(
        latency=0.05,
        faults=(
            MocapFault.parse('a:nan:0.1:0.2'),
            MocapFault.parse('b:stop:0:1'),
            MocapFault.parse('a:jump:0.22:0.24'),
        ),
    )
    for k in range(30):
        model.capture(k * 0.01, {'a': (1.0, 2.0, 0.0), 'b': (3.0, 3.0, 0.0)})
    out = model.deliver(0.3)
    assert {s.subject for s in out} == {'a'}
    assert all(math.isnan(s.position[0]) == (0.1 <= s.stamp < 0.2) for s in out)
    jumped = [s.stamp for s in out if s.position[0] == pytest.approx(2.0)]
    assert jumped == pytest.approx([0.22, 0.23])
    assert max(s.stamp for s in out) == pytest.approx(0.25)  # 50 ms late
    with pytest.raises(ValueError, match='kind'):
        MocapFault.parse('a:smoke:0:1')


def test_a_sheep_pressed_against_another_slides_around_it():
    # The herder behind a pushes it diagonally at b: neither the straight move nor a
    # slide along an axis keeps the spacing, but going round b does.
    herders = np.array([[2.5, 1.6], [4.0, 4.5], [6.0, 2.5], [4.0, 0.2]])
    sheep = np.array([[3.787, 2.287], [4.0, 2.5]])
    flock = Flock(['a', 'b'], ['wander'], MAP)
    v = flock.velocities(Phase.REPULSION, sheep, herders, 0.0, 0.05)
    assert np.hypot(*v[0]) > 0.03
    after = sheep[0] + 0.05 * v[0]
    assert np.hypot(*(after - sheep[1])) >= np.hypot(*(sheep[0] - sheep[1])) - 1e-12
    assert np.hypot(*(herders - after).T).min() >= np.hypot(*(herders - sheep[0]).T).min()


@pytest.mark.parametrize('seed', range(4))
def test_the_planners_repulsion_prediction_moves_a_flock_as_the_simulated_one(seed):
    # The planner's 'repulsion' prediction (sheep_prediction.predict_repelled) is this
    # module's repulsion phase: the same eq. (6), the same spacing and slides. Three sheep in
    # a still hexagon, off its centre, repelled for 1.2 s at the world's 50 ms tick.
    from herding_planner.planning.sheep_prediction import predict_repelled

    rng = np.random.default_rng(seed)
    angles = 2 * np.pi * np.arange(6) / 6 + rng.uniform(0, np.pi)
    herders = np.array([4.0, 2.5]) + 0.7 * np.c_[np.cos(angles), np.sin(angles)]
    triangle = [[0.0, 0.0], [0.3, 0.0], [0.0, 0.3]]
    sheep = np.array([4.0, 2.5]) + rng.uniform(-0.1, 0.1, 2) + triangle
    flock = Flock(['a', 'b', 'c'], ['wander'], MAP)
    simulated = sheep.copy()
    for _ in range(24):
        velocities = flock.velocities(Phase.REPULSION, simulated, herders, 0.0, 0.05)
        simulated = simulated + 0.05 * velocities
    # A move whose largest herder displacement is 0.1 m, at 12 s of repulsion per metre.
    before = herders.copy()
    before[0] += [0.1, 0.0]
    predicted = predict_repelled(sheep, before, herders, 12.0, 0.2, 0.3)
    assert np.abs(predicted - sheep).max() > 0.02  # the flock did move
    np.testing.assert_allclose(predicted, simulated, atol=1e-9)
