# A task file with a typo: a clear, reported abort before the robot moves.
task: data/typo_task.yaml
seed: 12
outcome: abort
