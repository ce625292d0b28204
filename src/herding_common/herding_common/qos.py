"""
The QoS profiles of the system's topics, in one place.

So every publisher and subscriber of a topic agrees (an incompatible pair exchanges
nothing, silently).

* PLAN_QOS: the planner's commands and status (phase, waypoints, cage status, LEDs):
  reliable and transient-local with depth 1, so a node that starts late, or restarts,
  gets the latest command at once.
* POSE_QOS: motion-capture poses and velocity commands: best effort, the newest wins
  (rclpy's sensor-data profile).
"""

from __future__ import annotations

from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.qos import DurabilityPolicy, qos_profile_sensor_data, QoSProfile, ReliabilityPolicy

PLAN_QOS = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
POSE_QOS = qos_profile_sensor_data

# Keyword arguments for create_publisher / create_subscription on high-rate topics: no
# QoS-event handlers. rclpy's wait-set executors put every handler into the wait set of
# every spin; with the default handlers a MultiThreadedExecutor node with 14 subscriptions
# took 42 % of a core for 8 pose streams at 200 Hz and kept up with only 57 % of them,
# without them 19 % and 82 % (same machine, busy). Plan topics keep theirs: an
# incompatible QoS there is worth a warning.
NO_EVENTS_PUB = {'event_callbacks': PublisherEventCallbacks(use_default_callbacks=False)}
NO_EVENTS_SUB = {'event_callbacks': SubscriptionEventCallbacks(use_default_callbacks=False)}
