# goto kitchen from home with the default start noise (the robot is told it starts at home).
# Run: servicebot goto kitchen --scenario scenarios/navigation/home_to_kitchen.yaml --json
house: ../../assets/house.yaml
seed: 3
robot: {start: home, noise: [0.1, 0.1, 5]}
