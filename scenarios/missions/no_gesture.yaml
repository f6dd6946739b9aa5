# The person shows no gesture: the robot waits, says why it stops, and aborts safely.
task: ../../tasks/greet_person.yaml
seed: 11
person: {image: people/person_sitting.jpg}
outcome: abort
time_limit: 150
