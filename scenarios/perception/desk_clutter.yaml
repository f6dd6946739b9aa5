# Clutter in the catalog's colours on the desk (an orange ball, a red box, a yellow box) beside the drink
# and the pringles: the recognizer must say "none" to it.
house: ../../assets/house.yaml
seed: 5
objects:
  orange ball: {place: desk, position: [6.62, 12.55]}
  red box: {place: desk, position: [7.0, 12.75]}
  yellow box: {place: desk, position: [7.4, 12.5]}
