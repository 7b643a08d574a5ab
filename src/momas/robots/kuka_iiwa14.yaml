# KUKA LBR iiwa 14 R820 (7 revolute joints), read at run time from the URDF that the PyPI package
# rtb-data (Robotics Toolbox for Python's data) ships, mounted on a differential-drive base.
name: kuka_iiwa14
description: KUKA LBR iiwa 14 R820 (7 joints, URDF from rtb-data) on a differential-drive base
urdf:
  package: rtbdata
  path: xacro/kuka_description/kuka_lbr_iiwa/urdf/lbr_iiwa_14_r820.urdf
  tip: tool0
mount_mm: [250, 0, 400]
base:
  type: differential_drive
  footprint_mm: [900, 600]
  wheel_radius_mm: 100
  track_mm: 500
