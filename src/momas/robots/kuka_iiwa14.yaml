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
# Motion limits (momas.robot.motion_limits): the joint velocities come from the URDF (KUKA's data
# sheet: 85, 85, 100, 75, 130, 135, 135 deg/s); the efforts are the data sheet's maximum torques
# (the URDF says 0); accelerations, jerks and the base's limits are estimates.
motion_limits:
  note: joint velocities from the URDF, efforts from KUKA's data sheet; accelerations, jerks and the base are estimates
  joints:
    default: {acceleration_deg_s2: 200, jerk_deg_s3: 1000}
    joint_a1: {effort_nm: 320}
    joint_a2: {effort_nm: 320}
    joint_a3: {effort_nm: 176}
    joint_a4: {effort_nm: 176}
    joint_a5: {effort_nm: 110}
    joint_a6: {effort_nm: 40}
    joint_a7: {effort_nm: 40}
  base: {velocity_mm_s: 500, acceleration_mm_s2: 500, jerk_mm_s3: 2500,
         angular_velocity_deg_s: 60, angular_acceleration_deg_s2: 120, angular_jerk_deg_s3: 600}
