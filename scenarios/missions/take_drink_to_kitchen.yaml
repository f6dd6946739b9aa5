task: ../../tasks/take_object.yaml
params: {object: drink, location: kitchen}
seed: 5
robot: {start: home, noise: [0.1, 0.1, 5]}
objects: {drink: {noise: [0.03, 0.03, 30]}}
time_limit: 220
