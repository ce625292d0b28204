"""
Herding by caging: bringup.

The closed-loop simulation demo (every node its own process over DDS), the mission recorder and
log, the independent escape check and the mission figures; the package's share/ holds the launch
files, parameter files and the RViz configuration.
"""
