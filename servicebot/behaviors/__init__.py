"""py_trees behaviours over the skills, and task files compiled to trees.

- :mod:`~servicebot.behaviors.base`: MissionBehaviour (declared parameters, context, events)
- :mod:`~servicebot.behaviors.task_file`: the task-file language, validation and compilation
- :mod:`~servicebot.behaviors.runner`: ticking a tree against the simulator; reports
- behaviour modules: :mod:`~servicebot.behaviors.basic` (say, wait, move_head, back_up), ...
"""
