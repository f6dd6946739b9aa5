# A box in the dining hall on the way from the living room to the shelf room door.
# servicebot goto shelf --scenario scenarios/navigation/box_before_shelf_room.yaml --json
house: ../../assets/house.yaml
seed: 7
robot: {start: living room, noise: [0.1, 0.1, 5]}
obstacles:
  - {name: box, center: [1.6, 7.3], size: [0.4, 0.4, 0.5]}
