# The drink is gone from the desk: find_object must report "not found" after searching it.
house: ../../assets/house.yaml
seed: 3
remove_objects: [drink]
