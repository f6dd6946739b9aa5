# Find an object on a surface: go there, search with the head (and by turning), report where it is.
task: find_object
description: Go to a place and find an object on it.
params:
  object: drink
  location: desk
root:
  sequence:
    - navigate_to: {location: "{location}"}
    - find_object: {object: "{object}", place: "{location}"}
    - say: {text: "I found the {object}"}
