# The node-test harness (ros_harness.py) and pytester, for the harness's own tests.
pytest_plugins = ['ros_harness', 'pytester']
