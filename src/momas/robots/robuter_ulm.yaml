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
