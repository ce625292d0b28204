"""
The planner node's parameters.

The table it declares (and docs/parameters.md is made from), and :class:`PlannerParams`, the
checked values the node runs with. Units: metres, seconds, m/s, Hz.
"""

from __future__ import annotations

from dataclasses import dataclass

from herding_common import topics
from herding_common.parameters import declare_parameters, Param
from herding_planner.mission.mission_state import ACQUISITION_MODES, MissionConfig
from herding_planner.planning.maps import HerdingMap, map_from_spec, MapError, with_goal
from herding_planner.planning.planner_config import PlannerConfig, SHEEP_PREDICTIONS

NODE_NAME = 'herding_planner'

PARAMETERS = (
    Param('map', 'lab_narrow_passage', 'shipped map name or YAML map file'),
    Param(
        'goal_region',
        [0.0],
        "[xmin, ymin, xmax, ymax] or x0, y0, x1, y1, ... [m]; [0.0] = the map's goal",
    ),
    Param(
        'herder_names',
        ['herder_0', 'herder_1', 'herder_2', 'herder_3'],
        'herder subject names (>= 3)',
    ),
    Param('sheep_names', ['sheep_0', 'sheep_1'], 'sheep subject names (>= 1)'),
    Param(
        'frame_id',
        'world',
        'frame of every incoming pose (poses in another frame are refused) and of '
        'every outgoing message',
    ),
    Param(
        'pose_topic',
        topics.MOCAP_POSE,
        "pose topic per subject, relative to the node's namespace unless it "
        "starts with /; {name} is replaced by the subject's name",
    ),
    Param('herder_speed', 0.2, 'v_r: herder speed the plan assumes [m/s]', 1e-3, 10.0),
    Param(
        'sheep_speed', 0.08, "v_s: bound on the sheep's speed while herders move [m/s]", 0.0, 10.0
    ),
    Param(
        'repulsion_ratio',
        1.0,
        't_R / t_H: repulsion phase length per herding phase length',
        1e-3,
        1000.0,
    ),
    Param('safety_margin', 0.15, 'd_CSM: cage margin the acquisition aims for [m]', 0.0, 100.0),
    Param(
        'min_cage_margin',
        0.12,
        "planned cages keep at least this margin (or the measured start's, if that "
        'is lower) [m]; > step_slack',
        0.0,
        100.0,
    ),
    Param(
        'sheep_spacing',
        0.3,
        "how far apart the sheep keep (the planner's sheep prediction uses it) [m]",
        0.0,
        100.0,
    ),
    Param(
        'sheep_prediction',
        'carried',
        "how the planner predicts the flock: 'carried' (the sheep move with the cage, "
        "then settle away from the nearest herder) or 'repulsion' (they stand while the "
        'herders move, then follow the repulsion rule of eq. (6) for t_R = repulsion_ratio '
        'x the herding time, as the simulated sheep do: wider cages and fewer steps with '
        'long repulsion phases, longer missions with short ones; '
        'docs/results/repulsion_prediction.md)',
        choices=SHEEP_PREDICTIONS,
    ),
    Param(
        'sheep_repulsion_speed',
        0.2,
        "v_R of eq. (6): the sheep's top speed away from a still herder, for the "
        "'repulsion' prediction [m/s]",
        0.0,
        10.0,
    ),
    Param(
        'acquisition_mode',
        'smallest_cage',
        'Algorithm 1 (smallest cage) or Algorithm 2 (fewest herders)',
        choices=ACQUISITION_MODES,
    ),
    Param(
        'planning_time_limit',
        10.0,
        "CPU time of one planning attempt [s] (the planning process's own, so "
        'that a busy machine does not cut the search short)',
        1e-3,
        3600.0,
    ),
    Param(
        'planning_wall_limit',
        60.0,
        'wall-clock cap of one planning attempt [s] (at least planning_time_limit)',
        1e-3,
        36000.0,
    ),
    Param(
        'planning_node_budget',
        0,
        '> 0: a planning attempt ends after this many tree nodes instead of after '
        'planning_time_limit (planning_wall_limit still caps it), so that a seed '
        'gives the same decisions on any machine: for simulation, where a mission '
        'then replays offline from its log; 0: CPU time',
        0,
        10_000_000,
    ),
    Param('seed', 0, 'seed of the RRT caging planner', 0, 2**31 - 1),
    Param('autostart', True, 'start a mission to the goal as soon as every subject is seen'),
    Param('control_rate', 100.0, 'scheduler rate [Hz]: a phase ends at a tick', 0.1, 1000.0),
    Param('monitor_rate', 5.0, 'live cage monitor rate [Hz]', 0.1, 1000.0),
    Param('heartbeat_rate', 10.0, 'phase flag rate [Hz]', 0.1, 1000.0),
    Param('pose_timeout', 1.0, 'a subject whose pose is older is missing [s]', 1e-3, 60.0),
    Param(
        'max_plausible_speed',
        0.5,
        "a herder's pose moving faster than this (its speed limit, with room for "
        'mocap noise) is a glitch: the herder is unseen until its pose is plausible again [m/s]',
        1e-3,
        100.0,
    ),
    Param(
        'herder_lost_timeout',
        5.0,
        'a herder the mocap has not seen for this long in a mission, while it '
        'sees the others, has failed and the cage is re-formed without it [s]; '
        '0: hold until it is seen again',
        0.0,
        3600.0,
    ),
    Param(
        'horizon_replans',
        0,
        'a path step safe only in part for the measured flock is first planned anew '
        'from the measured state (a receding horizon), up to this many times in a row; '
        '0: take the part at once (each attempt plans to the goal: seconds while the team holds)',
        0,
        1000,
    ),
    Param(
        'partial_plans',
        True,
        'a planning attempt that finds no path to the goal returns the path to the '
        'cage that took the flock farthest along (at least 0.1 m), and the mission '
        'plans on from where it ends (a receding horizon); false: only full paths',
    ),
    Param(
        'start_widening',
        0,
        '> 0: a plan from a cage below min_cage_margin first widens it in up to this '
        'many widening steps of its own and searches on from the widened cage, its '
        'margin the floor; 0 (default): the search grows from the thin cage itself '
        '(docs/results/start_widening.md)',
        0,
        1000,
    ),
    Param(
        'recovery_margin',
        0.06,
        'a cage measured below this margin is first widened in place, in safe '
        "moves, before each planning attempt, so that the plan's steps are not all "
        'tiny [m]; 0: never',
        0.0,
        100.0,
    ),
    Param(
        'step_slack',
        0.02,
        'a step must beat Proposition 2 by this margin, for command latency (the sheep '
        "poses' age is counted on top) [m]",
        0.0,
        1.0,
    ),
    Param(
        'widening_reserve',
        0.01,
        "path steps (and the planner's) beat Proposition 2 by step_slack plus "
        'this, widening moves by step_slack alone, so that a cage worn down by the '
        'path can still be widened [m]',
        0.0,
        1.0,
    ),
    Param(
        'wear_floor',
        0.0,
        "> 0: a path step or widening move (and the planner's) may not leave the sheep, "
        'wherever they run in its herding phase, a margin below this or below the '
        'measured one if that is lower, so that an escaping flock cannot wear the cage '
        'down to step_slack, where no move is allowed [m]; 0 (default): Proposition 2 '
        'alone (docs/results/wear_floor.md)',
        0.0,
        1.0,
    ),
    Param(
        'bridge_timeout',
        2.0,
        'a herder whose bridge was heard and then is silent this long (wall time) '
        'has failed [s]; 0: do not watch the bridges',
        0.0,
        3600.0,
    ),
    Param(
        'mission_record',
        '',
        'file that holds the running mission until it ends, so that a restarted '
        "planner resumes it ('' = none)",
    ),
    Param(
        'planning_log',
        '',
        'file to which every planning attempt is appended as one JSON line (the map, the '
        "request, the configuration, the result), for replay_planning ('' = none)",
    ),
    Param(
        'mission_record_max_age',
        120.0,
        'a mission record last touched longer ago than this (wall time) is not resumed [s]',
        1e-3,
        1e6,
    ),
)


@dataclass(frozen=True)
class PlannerParams:
    map: str  # noqa: A003  (the ROS parameter's name)
    goal_region: list
    herder_names: list
    sheep_names: list
    frame_id: str
    pose_topic: str
    herder_speed: float
    sheep_speed: float
    repulsion_ratio: float
    safety_margin: float
    min_cage_margin: float
    sheep_spacing: float
    sheep_prediction: str
    sheep_repulsion_speed: float
    acquisition_mode: str
    planning_time_limit: float
    planning_wall_limit: float
    planning_node_budget: int
    seed: int
    autostart: bool
    control_rate: float
    monitor_rate: float
    heartbeat_rate: float
    pose_timeout: float
    max_plausible_speed: float
    herder_lost_timeout: float
    horizon_replans: int
    partial_plans: bool
    start_widening: int
    recovery_margin: float
    step_slack: float
    widening_reserve: float
    wear_floor: float
    bridge_timeout: float
    mission_record: str
    planning_log: str
    mission_record_max_age: float

    @classmethod
    def from_node(cls, node) -> PlannerParams:
        """Declare the parameters on ``node`` and check them; ValueError names a bad one."""
        return cls.from_values(declare_parameters(node, PARAMETERS))

    @classmethod
    def from_values(cls, values: dict) -> PlannerParams:
        p = cls(**{k: (list(v) if isinstance(v, (list, tuple)) else v) for k, v in values.items()})
        names = p.herder_names + p.sheep_names
        if len(p.herder_names) < 3:
            raise ValueError(
                f'herder_names: a cage needs at least 3 herders, got {p.herder_names}'
            )
        if not p.sheep_names:
            raise ValueError('sheep_names is empty')
        if len(set(names)) != len(names) or '' in names:
            raise ValueError(f'subject names must be unique and not empty: {names}')
        if not p.frame_id:
            raise ValueError('frame_id is empty')
        topics.check_pose_topic(p.pose_topic)
        if p.planning_wall_limit < p.planning_time_limit:
            raise ValueError(
                f'planning_wall_limit ({p.planning_wall_limit} s) must be at least '
                f'planning_time_limit ({p.planning_time_limit} s)'
            )
        return p

    def planner_config(self, attempt: int, step_slack: float, time_limit: float) -> PlannerConfig:
        """
        Return the RRT caging planner's configuration for planning attempt ``attempt``.

        ``attempt`` counts from 0; its seed is ``seed + attempt``. Its steps beat Proposition
        2 by ``step_slack`` [m] (the phase scheduler's plan_slack), with ``time_limit`` [s] of
        CPU (the mission's: a herding goal may set its own) unless a node budget is set.
        """
        wall_cap = max(self.planning_wall_limit, time_limit)
        budget = self.planning_node_budget
        limits = (
            {'time_limit': wall_cap, 'time_clock': 'wall', 'max_nodes': budget}
            if budget > 0
            else {'time_limit': time_limit, 'time_clock': 'cpu', 'wall_time_cap': wall_cap}
        )
        return PlannerConfig(
            herder_speed=self.herder_speed,
            sheep_speed=self.sheep_speed,
            **limits,
            seed=self.seed + attempt,
            sheep_spacing=self.sheep_spacing,
            repulsion_ratio=self.repulsion_ratio if self.sheep_prediction == 'repulsion' else 0.0,
            sheep_repulsion_speed=self.sheep_repulsion_speed,
            min_margin=self.min_cage_margin,
            step_slack=step_slack,
            partial_paths=self.partial_plans,
            wear_floor=self.wear_floor,
            start_widening=self.start_widening,
        )

    def mission_config(self) -> MissionConfig:
        """Return the phase scheduler's configuration."""
        return MissionConfig(
            self.herder_speed,
            self.sheep_speed,
            self.repulsion_ratio,
            self.safety_margin,
            self.acquisition_mode,
            step_slack=self.step_slack,
            recovery_margin=self.recovery_margin,
            widening_reserve=self.widening_reserve,
            horizon_replans=self.horizon_replans,
            wear_floor=self.wear_floor,
        )

    def herding_map(self) -> HerdingMap:
        """Return the map parameter's map, with goal_region's goal if it gives one."""
        herding_map = map_from_spec(self.map)
        if list(self.goal_region) != [0.0]:
            herding_map = with_goal(herding_map, goal_region_polygon(self.goal_region))
        return herding_map


def goal_region_polygon(values) -> list:
    """goal_region's numbers as with_goal takes them: a rectangle, or x, y pairs."""
    values = list(values)
    if len(values) == 4:
        return values
    if len(values) < 6 or len(values) % 2:
        raise MapError(
            f'goal_region needs 4 numbers (a rectangle) or >= 3 x, y pairs, got {len(values)} '
            'numbers'
        )
    return [values[i: i + 2] for i in range(0, len(values), 2)]
