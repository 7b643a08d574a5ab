# A pillar stands on the straight line from the robot to the target: the base must go around it.
target_mm: [4000, 0, 900]
base: {x_mm: 0, y_mm: 0, theta: 0}
joints_q: [0, 0, 0, 0, 0, 0]
steps: [8, 100, 8]
step_policy: halving
tolerance_mm: 0.01
obstacles:
  - circle: {centre_mm: [2000, 0], radius_mm: 300}
