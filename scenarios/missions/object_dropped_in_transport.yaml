# The drink slips out of the gripper on the way: the robot must notice and abort clearly, not crash.
task: ../../tasks/take_object.yaml
params: {object: drink, location: kitchen}
seed: 7
events: [{after: grasped, delay: 6, drop_object: drink}]
outcome: abort
time_limit: 240
