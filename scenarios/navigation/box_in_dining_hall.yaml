# A box on the straight route from the entrance to the table (the bench's "box in a corridor" case):
# the robot passes it on either side. Run from the entrance location, e.g.
# servicebot goto table --scenario scenarios/navigation/box_in_dining_hall.yaml --json
house: ../../assets/house.yaml
seed: 6
robot: {start: entrance, noise: [0.1, 0.1, 5]}
obstacles:
  - {name: box, center: [5.8, 7.05], size: [0.4, 0.4, 0.5]}
