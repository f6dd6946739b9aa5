# Fetch a drink: from home, go to the desk, find the drink, grasp it, take it to the person in the
# living room, hand it over (or put it on the low table beside them), report by voice, go home.
task: fetch_drink
description: Bring the drink from the desk to the person in the living room.
params:
  object: drink
  from: desk
  to: living room
root:
  sequence:
    - say: {text: "I am going to the {from} to get the {object}"}
    - navigate_to: {location: "{from}"}
    - find_object: {object: "{object}", place: "{from}"}
    - grasp: {object: "{object}"}
    - say: {text: "I have the {object}"}
    - guard:                    # an object slipping out on the way stops the drive at once
        name: Carry it there
        condition: {holding: {}}
        child:
          sequence:
            - carry: {}
            - back_up: {}
            - navigate_to: {location: "{to}"}
    - fallback:
        - hand_over: {}
        - place_on: {place: low table}
    - say: {text: "Here is your {object}"}
    - prepare_arms: {}          # bring the arm in (held out, or over the table) before driving
    - navigate_to: {location: home}
expect:
  - any_of:
      - object_held_out: {object: "{object}", location: "{to}"}
      - object_on: {object: "{object}", place: low table}
  - no_wall_collisions: {}
