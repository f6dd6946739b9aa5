# A box the map does not know fills the office's only door: no way round. The robot must try its
# recoveries, then ask aloud for the way to be cleared; a person takes the box away and it goes on.
task: ../../tasks/go_to.yaml
params: {location: desk}
seed: 13
robot: {start: home, noise: [0.1, 0.1, 5]}
obstacles: [{name: box, center: [7.0, 8.75], size: [1.3, 0.4, 0.6]}]
events: [{after: asked_for_help, delay: 5, remove_obstacle: box}]
time_limit: 240
