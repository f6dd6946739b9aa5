# Localize around the start pose, then drive to a named location (what `servicebot goto` runs).
task: goto
description: Localize with the particle filter, then plan, follow and avoid to a named location.
params:
  location: kitchen
  start: ""  # a named location the robot starts at; empty: the house file's start pose
root:
  sequence:
    - localize: {mode: tracking, near: "{start}"}
    - navigate_to: {location: "{location}"}
expect:
  - robot_at: {location: "{location}", within_m: 0.1, within_deg: 5}
  - no_wall_collisions: {}
