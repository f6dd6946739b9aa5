# fetch_drink with the robot's start and the drink's pose jittered (seeded).
task: ../../tasks/fetch_drink.yaml
seed: 2
robot: {start: home, noise: [0.1, 0.1, 5]}
objects: {drink: {noise: [0.03, 0.03, 30]}}
time_limit: 200
