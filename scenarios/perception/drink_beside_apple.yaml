# A red apple right beside the orange drink on the desk: similar colours, 3 cm apart.
house: ../../assets/house.yaml
seed: 4
objects:
  apple: {place: desk, position: [6.955, 12.5]}
