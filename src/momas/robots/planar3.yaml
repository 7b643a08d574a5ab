# A planar 3-joint arm on a differential-drive base: the thesis's illustration of one agent per
# axis of a 3-axis arm. Standard DH rows (RotZ(theta) TransZ(d) TransX(a) RotX(alpha)): a fixed first
# row turns the joint axes horizontal, so the arm moves in the vertical plane x-z of the base; the
# base puts that plane anywhere on the floor. Closed form (base frame, mount at the origin):
#   x = L1 cos q1 + L2 cos(q1+q2) + L3 cos(q1+q2+q3),  z = L1 sin q1 + L2 sin(q1+q2) + L3 sin(q1+q2+q3).
name: planar3
description: planar 3-joint arm (450, 400, 250 mm links, vertical plane) on a differential-drive base
units:
  length: mm
  angle: deg
convention: dh
mount_mm: [200, 0, 450]
base:
  type: differential_drive
  footprint_mm: [700, 500]
  wheel_radius_mm: 80
  track_mm: 420
chain:
  - {name: vertical_plane, theta: 0, d: 0, a: 0, alpha: 90}        # fixed: z1 = -y of the mount
  - {name: shoulder, theta: q, d: 0, a: 450, alpha: 0, limits: [-90, 180]}
  - {name: elbow,    theta: q, d: 0, a: 400, alpha: 0, limits: [-150, 150]}
  - {name: wrist,    theta: q, d: 0, a: 250, alpha: 0, limits: [-150, 150]}
# Motion limits (momas.robot.motion_limits): estimates for an illustration robot.
motion_limits:
  note: estimates (an illustration robot)
  joints:
    default: {velocity_deg_s: 60, acceleration_deg_s2: 120, jerk_deg_s3: 600}
    shoulder: {effort_nm: 60}
    elbow: {effort_nm: 40}
    wrist: {effort_nm: 20}
  base: {velocity_mm_s: 400, acceleration_mm_s2: 400, jerk_mm_s3: 2000,
         angular_velocity_deg_s: 60, angular_acceleration_deg_s2: 120, angular_jerk_deg_s3: 600}
# Collision geometry (momas.robot.geometry): estimates, for a tabletop-sized arm.
geometry:
  base: {height_mm: 400}
  links:
    - null                              # the shoulder is at the mount: no column
    - {shape: capsule, radius_mm: 40}
    - {shape: capsule, radius_mm: 35}
    - {shape: capsule, radius_mm: 30}
  gripper: {size_mm: [60, 60, 80]}
