task: typo
root:
  sequence:
    - navigate_to: {locaton: kitchen}
