# The house: one file that both the simulator and the map are built from.
# Modeled on the course apartment: 10 x 13 m, living room, kitchen, dining area and hall, shelf room,
# office, entrance. Coordinates in metres in the map frame (x east, y north, origin at the south-west
# outer corner); yaw in degrees, counter-clockwise from +x. Format: assets/README.md.
name: course apartment
size: [10.0, 13.0]
wall_height: 2.0
wall_thickness: 0.1
catalog: objects.yaml

walls:
  # Outer walls.
  - {from: [0, 0], to: [10, 0]}
  - {from: [10, 0], to: [10, 13]}
  - {from: [10, 13], to: [0, 13]}
  - {from: [0, 13], to: [0, 0]}
  # Living room | kitchen, with a door.
  - {from: [6, 0], to: [6, 5], doors: [{at: 3.5, width: 1.2}]}
  # Living room and kitchen | dining hall.
  - {from: [0, 5], to: [10, 5], doors: [{at: 3.0, width: 1.2}, {at: 8.0, width: 1.2}]}
  # Dining hall | shelf room and office.
  - {from: [0, 9], to: [10, 9], doors: [{at: 2.0, width: 1.2}, {at: 7.0, width: 1.2}]}
  # Shelf room | office.
  - {from: [4, 9], to: [4, 13]}

rooms:
  - {name: living room, min: [0, 0], max: [6, 5]}
  - {name: kitchen, min: [6, 0], max: [10, 5]}
  - {name: dining hall, min: [0, 5], max: [10, 9]}
  - {name: shelf room, min: [0, 9], max: [4, 13]}
  - {name: office, min: [4, 9], max: [10, 13]}

furniture:
  - {name: sofa, center: [2.0, 0.5], size: [2.0, 0.8, 0.45], color: [0.35, 0.25, 0.5]}
  - {name: sofa back, center: [2.0, 0.15], size: [2.0, 0.2, 0.85], color: [0.3, 0.2, 0.45]}
  - {name: low table, center: [2.0, 1.9], size: [1.0, 0.6, 0.45], color: [0.55, 0.4, 0.25]}
  - {name: armchair, center: [5.3, 0.6], size: [0.8, 0.8, 0.45], color: [0.35, 0.25, 0.5]}
  - {name: kitchen counter, center: [9.65, 2.5], size: [0.6, 2.6, 0.9], color: [0.85, 0.85, 0.8]}
  - {name: fridge, center: [9.6, 0.45], size: [0.7, 0.7, 1.8], color: [0.9, 0.9, 0.92]}
  - {name: dining table, center: [3.0, 7.2], size: [1.6, 0.9, 0.75], color: [0.6, 0.42, 0.25]}
  - {name: chair 1, center: [2.5, 8.1], size: [0.45, 0.45, 0.9], color: [0.45, 0.3, 0.2]}
  - {name: chair 2, center: [3.5, 8.1], size: [0.45, 0.45, 0.9], color: [0.45, 0.3, 0.2]}
  - {name: shelf, center: [2.0, 12.75], size: [1.6, 0.4, 0.8], color: [0.5, 0.35, 0.2]}
  - {name: bookcase, center: [0.25, 11.0], size: [0.4, 1.2, 1.8], color: [0.5, 0.35, 0.2]}
  - {name: desk, center: [7.0, 12.65], size: [1.2, 0.6, 0.75], color: [0.75, 0.7, 0.6]}
  - {name: office chair, center: [8.6, 12.0], size: [0.5, 0.5, 0.9], color: [0.2, 0.2, 0.2]}
  - {name: coat rack, center: [9.7, 8.6], size: [0.4, 0.4, 1.7], color: [0.3, 0.2, 0.15]}

# Surfaces objects can be put on: the top of a piece of furniture, less a margin from its edges.
places:
  - {name: desk, furniture: desk, margin: 0.08}
  - {name: dining table, furniture: dining table, margin: 0.1}
  - {name: kitchen counter, furniture: kitchen counter, margin: 0.08}
  - {name: low table, furniture: low table, margin: 0.08}
  - {name: shelf, furniture: shelf, margin: 0.06}

objects:
  - {name: drink, place: desk, position: [6.85, 12.5], yaw: 0}
  - {name: pringles, place: desk, position: [7.15, 12.5], yaw: 0}
  - {name: apple, place: kitchen counter, position: [9.6, 3.0], yaw: 0}

# Where the robot can be sent: a pose (x, y, yaw deg) and, where it faces a surface, that place.
locations:
  home: {pose: [5.0, 7.0, 0]}
  kitchen: {pose: [9.0, 2.5, 0], place: kitchen counter}
  table: {pose: [3.0, 6.35, 90], place: dining table}
  desk: {pose: [7.0, 12.0, 90], place: desk}
  living room: {pose: [3.3, 3.3, 180], place: low table}
  shelf: {pose: [2.0, 12.2, 90], place: shelf}
  entrance: {pose: [9.0, 7.0, 0]}

# A person standing in the living room, holding up a photo the robot's camera can see.
person: {position: [1.9, 3.3], yaw: 0, image: people/thumbs_up_hand.jpg, height: 1.7}

robot:
  start: home
