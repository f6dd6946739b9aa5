# The course's final project, by (typed) command, confirmed with "yes".
task: ../../tasks/serve_command.yaml
command: ["robot take the pringles to the table", "yes"]
seed: 4
robot: {start: home, noise: [0.1, 0.1, 5]}
expect: [{object_on: {object: pringles, location: table}}, {no_wall_collisions: {}}]
time_limit: 220
