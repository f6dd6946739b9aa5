# The course's final project: "robot take the <object> to the <location>".
# Go where the object is, find it, grasp it (left arm for the pringles, right for the drink: the grasp
# chooses; it first shifts the base along the surface when the object is out of reach to one side, as
# the apple at the end of the kitchen counter is), tuck it in, back up, go to the location, and put it
# down on the surface that location faces; where there is none in reach (home, the entrance, the living
# room, whose low table is beside the person, not in front of the robot) hold it out to the person
# there instead. Then come back.
task: take_object
description: Take an object from where it stands to a named location and put it down (or hand it over) there.
params:
  object: pringles
  location: table
  from: desk          # the location facing the surface the object stands on (the kitchen for the apple)
root:
  sequence:
    - say: {text: "I am going to take the {object} to the {location}"}
    - navigate_to: {location: "{from}"}
    - retry:
        times: 2
        child:
          sequence:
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
            - navigate_to: {location: "{location}"}
    - fallback:
        name: Put it down or hand it over
        children:
          - sequence:
              name: Put it down
              children:
                - place_on: {location: "{location}"}
                - say: {text: "I have put the {object} down at the {location}"}
          - sequence:
              name: Hand it over
              children:
                - hand_over: {}
                - say: {text: "Here is the {object}"}
                - wait: {seconds: 2}
                - carry: {}
    - back_up: {distance: 0.4}
    # The arm that put the object down is still reaching out over the surface: bring it in before driving
    # (an arm sticking out catches door frames). Holding the object, it stays held, close to the body.
    - prepare_arms: {}
    - navigate_to: {location: home}
expect:
  - any_of:
      - object_on: {object: "{object}", location: "{location}"}
      - object_held_out: {object: "{object}", location: "{location}"}
  - no_wall_collisions: {}
