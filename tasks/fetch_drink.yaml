# Fetch a drink: from home, go to the desk, find the drink, grasp it, take it to the person in the
# living room, hand it over (or put it on the low table beside them), report by voice, go home.
# The mission runner compiles this file into a py_trees behaviour tree.
task: fetch_drink
params:
  object: drink
  from: desk
  to: living room
steps:
  - say: "I am going to the {from} to get the {object}"
  - navigate_to: {location: "{from}"}
  - find_object: {object: "{object}", place: "{from}"}
  - grasp: {object: "{object}"}
  - say: "I have the {object}"
  - navigate_to: {location: "{to}"}
  - fallback:
      - hand_over: {}
      - place_on: {place: low table}
  - say: "Here is your {object}"
  - navigate_to: {location: home}
