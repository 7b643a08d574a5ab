# RobuTER/ULM: a differential-drive mobile base carrying the 6-joint ULM arm.
# Source: docs/spec.md section 1 (the 2014 thesis's MDH table; the mount offset is the one that
# reproduces every published effector position).
name: robuter_ulm
description: RobuTER mobile base (differential drive) with the 6-joint ULM arm
units:
  length: mm
  angle: deg
convention: mdh            # modified DH (Khalil-Kleinfinger / Craig): RotX(alpha) TransX(a) RotZ(theta) TransZ(d)
mount_mm: [30, 0, 640]     # B_T_M: pure translation from the base frame R_B to the arm base R_M
base:
  type: differential_drive # moves along its heading or turns in place; no sideways motion
  footprint_mm: [1000, 700]  # length, width (drawing and collision only; not from the thesis)
  wheel_radius_mm: 100       # drawing only
  track_mm: 560              # distance between the drive wheels (drawing only)
chain:
  - {name: joint1, alpha: 0,   a: 0,   d: 290,    theta: q, limits: [-95, 96]}
  - {name: joint2, alpha: 90,  a: 0,   d: 108.49, theta: q, limits: [-24, 88]}
  - {name: elbow_offset, alpha: -90, a: 402, d: 113, theta: 0}   # fixed frame
  - {name: joint3, alpha: 90,  a: 0,   d: 0,      theta: q, limits: [-2, 160]}
  - {name: joint4, alpha: 90,  a: 0,   d: 389,    theta: q, limits: [-50, 107]}
  - {name: joint5, alpha: -90, a: 0,   d: 0,      theta: q, limits: [-73, 40]}
  - {name: joint6, alpha: 90,  a: 0,   d: 220,    theta: q, limits: [-91, 91]}  # d: effector length
# Velocity, acceleration, jerk and effort limits (momas.robot.motion_limits): the thesis gives none;
# these are estimates for a lightweight 6-joint arm and a slow indoor base, used by
# --timed-trajectory, --rosbag and export-urdf. Angles in deg, lengths in mm, whatever `units` says.
motion_limits:
  note: estimates (the thesis gives no velocity, acceleration, jerk or effort)
  joints:
    default: {velocity_deg_s: 45, acceleration_deg_s2: 90, jerk_deg_s3: 450}
    joint1: {effort_nm: 100}
    joint2: {effort_nm: 120}
    joint3: {effort_nm: 80}
    joint4: {effort_nm: 30}
    joint5: {effort_nm: 20}
    joint6: {effort_nm: 10}
  base: {velocity_mm_s: 300, acceleration_mm_s2: 300, jerk_mm_s3: 1500,
         angular_velocity_deg_s: 45, angular_acceleration_deg_s2: 90, angular_jerk_deg_s3: 450}
# Collision geometry (momas.robot.geometry). ESTIMATES: the thesis gives the MDH table and no link
# dimensions; these are round sizes of the same order as the RobuTER/ULM's photographs, chosen to
# enclose the links rather than to model them.
geometry:
  base: {height_mm: 400}                # the footprint_mm box, 400 mm high, standing on the floor
  links:                                # from each frame to the next one (momas robots --json shows them)
    - {shape: cylinder, radius_mm: 90}  # mount column: R_M up to joint 1 (290 mm)
    - {shape: capsule, radius_mm: 80}   # joint1: the shoulder offset (108 mm)
    - {shape: capsule, radius_mm: 70}   # joint2: the upper arm (402 mm, 113 mm offset)
    - {shape: capsule, radius_mm: 60}   # joint3: the forearm (389 mm)
    - {shape: capsule, radius_mm: 60}   # joint4: no length: a sphere at the wrist centre
    - {shape: cylinder, radius_mm: 45}  # joint5: wrist to the effector point (220 mm), flat at the end
    - null                              # joint6: no length (the gripper box below is its body)
  gripper: {size_mm: [90, 90, 100]}     # box in the effector frame, ending at the effector point
