# A box the map does not know just north of the dining hall -> kitchen door: with the arms' clearance the
# door cannot be used, so the robot must see the box, mark it and re-plan through the living room.
# Run: servicebot goto kitchen --scenario scenarios/navigation/blocked_kitchen_door.yaml --json
house: ../../assets/house.yaml
seed: 4
robot: {start: home, noise: [0.1, 0.1, 5]}
obstacles:
  - {name: box, center: [7.9, 5.55], size: [0.4, 0.4, 0.5]}
