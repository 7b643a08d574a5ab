# A table stands between the robot and the target, which is just above the table top near its far
# edge: the base must stop at the table and the arm reach over it, keeping 20 mm from the table
# (and the base's own box clear of it). Without the table the same agents drive the base through it
# (tests/test_collision.py shows both; docs/features/geometry.md).
target_mm: [1400, 0, 800]
base: {x_mm: 0, y_mm: 0, theta: 0}
joints_q: [0, 30, 30, 0, 0, 0]
steps: [8, 100, 8]
step_policy: halving
tolerance_mm: 0.5
max_rounds: 5000
clearance_mm: 20
obstacles:
  - box: {centre_mm: [1250, 0, 360], size_mm: [500, 1000, 720], yaw_deg: 0}   # x 1000..1500, top at z = 720 mm
