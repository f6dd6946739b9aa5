# Serve a command: listen for a spoken (or typed) command, confirm it by voice or gesture, then run the
# task that does it (take / bring / go / find / stop). As a service robot would: when the command is not
# understood (or nothing is heard) it asks once more; a "no" (spoken or thumbs down) or no answer ends
# the mission, and every give-up is said aloud before the mission fails.
task: serve_command
description: Listen for a command, confirm it by voice or thumbs up, and carry it out.
params:
  timeout: 20.0        # sim seconds to wait for the person each time
root:
  sequence:
    - fallback:
        name: Hear a command
        children:
          - listen: {prompt: "What can I do for you?", timeout: "{timeout}"}
          - listen: {prompt: "Please say the command again.", timeout: "{timeout}"}
    - confirm_command: {timeout: "{timeout}"}
    - run_intent: {}
    - say: {text: "Done."}
