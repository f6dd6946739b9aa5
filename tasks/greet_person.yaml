# Greet the person in the living room: go there, look at them, say hello, wait for a gesture and answer
# it by voice. No gesture within the timeout: a safe abort (the robot stops and says why).
task: greet_person
description: Go to the person, greet them, react to their gesture.
params:
  location: living room
  timeout: 15.0
root:
  sequence:
    - navigate_to: {location: "{location}"}
    - move_head: {pan: 0.0, tilt: -0.3}
    - say: {text: "Hello! I am servicebot. How are you today? Show me a thumbs up or a thumbs down."}
    - wait_for_gesture: {kinds: [thumbs_up, thumbs_down, open_palm, victory], timeout: "{timeout}"}
    - fallback:
        name: React to the gesture
        children:
          - sequence: [{gesture_is: {kind: thumbs_up}}, {say: {text: "Great! I am glad to hear that."}}]
          - sequence: [{gesture_is: {kind: thumbs_down}}, {say: {text: "Oh, I am sorry. Can I help you?"}}]
          - sequence: [{gesture_is: {kind: open_palm}}, {say: {text: "Hello to you too!"}}]
          - say: {text: "Peace to you too!"}
