# Nothing the robot can do: it says it did not understand, asks again, then aborts with that reason.
task: ../../tasks/serve_command.yaml
command: ["dance for me", "sing a song"]
seed: 10
outcome: abort
time_limit: 90
