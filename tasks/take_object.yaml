# The course's final project: "robot take the <object> to the <location>".
# Go where the object is, find it, grasp it (left arm for the pringles, right for the drink: the grasp
# chooses), back up, go to the location, put it on the surface there, come back.
task: take_object
description: Take an object from where it stands to a named location and put it down there.
params:
  object: pringles
  location: table
  from: desk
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
    - carry: {}
    - back_up: {}
    - navigate_to: {location: "{location}"}
    - place_on: {location: "{location}"}
    - say: {text: "I put the {object} on the {location}"}
    - back_up: {distance: 0.4}
    - navigate_to: {location: home}
expect:
  - object_on: {object: "{object}", location: "{location}"}
  - no_wall_collisions: {}
