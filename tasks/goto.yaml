# Localize around the start pose, then drive to a named location (what `servicebot goto` runs).
task: goto
description: Localize with the particle filter, then plan, follow and avoid to a named location.
params:
  location: kitchen
root:
  sequence:
    - localize: {mode: tracking}
    - navigate_to: {location: "{location}"}
expect:
  - robot_at: {location: "{location}", within_m: 0.1, within_deg: 5}
  - no_wall_collisions: {}
