"""
The simulated world's command timeouts (no ROS).

A herder's command holds for the world's timeout, a sheep's only for its own, shorter one.
"""

from herding_planner.planning.workspace import Workspace
from herding_sheep_sim.world import Body, HERDER, SHEEP, World
import pytest


def test_a_sheep_whose_commands_stop_stands_still_sooner_than_a_herder():
    world = World(
        Workspace.rectangle(0.0, 0.0, 4.0, 4.0),
        [Body('h', HERDER, 1.0, 1.0), Body('s', SHEEP, 1.0, 3.0, command_timeout=0.15)],
        command_timeout=0.5,
    )
    assert world.command('h', 0.1, 0.0, 0.0, 'world') == ''
    assert world.command('s', 0.1, 0.0, 0.0, 'world') == ''
    for _ in range(40):  # 0.4 s, no new command
        world.step(0.01)
    sheep, herder = world.bodies['s'], world.bodies['h']
    assert sheep.x == pytest.approx(1.0 + 0.1 * 0.15, abs=0.0015)  # stopped after its 0.15 s
    assert herder.x == pytest.approx(
        1.0 + 0.1 * 0.4, abs=0.0015
    )  # still running on the world's 0.5 s
