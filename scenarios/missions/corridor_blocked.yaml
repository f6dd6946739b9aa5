# A box the map does not know stands in the doorway from the hall to the kitchen: re-plan around it.
task: ../../tasks/go_to.yaml
params: {location: kitchen}
seed: 8
robot: {start: home, noise: [0.1, 0.1, 5]}
obstacles: [{name: box, center: [7.4, 5.9], size: [0.5, 0.5, 0.6]}]
time_limit: 120
