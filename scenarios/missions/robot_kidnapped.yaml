# The robot is carried off to the shelf room door while driving: it must notice and re-localize.
task: ../../tasks/go_to.yaml
params: {location: kitchen}
seed: 9
events: [{at: 6, kidnap: [2.0, 7.5, 90]}]
time_limit: 180
