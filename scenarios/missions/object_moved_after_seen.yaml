# The drink is moved along the desk right after the robot saw it: the grasp must re-detect and retry.
task: ../../tasks/take_object.yaml
params: {object: drink, location: kitchen}
seed: 6
events: [{after: detected, move_object: {object: drink, position: [6.6, 12.55]}}]
time_limit: 240
