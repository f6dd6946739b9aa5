# Go to a named location (localize, plan, follow, avoid) and say so.
task: go_to
description: Drive to a named location.
params:
  location: kitchen
root:
  sequence:
    - say: {text: "I am going to the {location}", wait: false}
    - navigate_to: {location: "{location}"}
    - say: {text: "I arrived at the {location}"}
expect:
  - robot_at: {location: "{location}"}
  - no_wall_collisions: {}
