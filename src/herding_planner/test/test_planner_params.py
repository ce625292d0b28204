"""The planner node's parameters as the planner and the phase scheduler get them (no ROS)."""

from herding_planner.node.planner_params import PARAMETERS, PlannerParams
import pytest


def _params(**values) -> PlannerParams:
    defaults = {param.name: param.default for param in PARAMETERS}
    return PlannerParams.from_values({**defaults, **values})


def test_the_repulsion_prediction_gets_the_missions_repulsion_ratio():
    carried = _params(repulsion_ratio=4.0).planner_config(0, 0.03, 10.0)
    assert carried.repulsion_ratio == 0.0  # the default: sheep carried with the cage
    repelled = _params(
        repulsion_ratio=4.0, sheep_prediction='repulsion', sheep_repulsion_speed=0.15
    ).planner_config(0, 0.03, 10.0)
    assert repelled.repulsion_ratio == 4.0 and repelled.sheep_repulsion_speed == 0.15
    assert _params(repulsion_ratio=4.0).mission_config().repulsion_ratio == 4.0


def test_an_unknown_sheep_prediction_is_refused():
    (spec,) = [p for p in PARAMETERS if p.name == 'sheep_prediction']
    assert spec.problem('repulsion') == '' and spec.problem('carried') == ''
    assert spec.problem('settled')
    with pytest.raises(ValueError):
        _params(sheep_prediction='repulsion', sheep_repulsion_speed=-1.0).planner_config(
            0, 0.03, 10.0
        )
