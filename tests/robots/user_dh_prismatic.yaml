# A user robot in standard DH, metres and radians, with a prismatic joint (tests).
name: user_dh_prismatic
units: {length: m, angle: rad}
convention: dh
mount_mm: [100, 50, 300]
base: {type: differential_drive}
chain:
  - {name: turret, theta: q, d: 0.3, a: 0.05, alpha: 1.5707963267948966, limits: [-3, 3]}
  - {name: lift, theta: 0.2, d: q, a: 0.1, alpha: -1.5707963267948966, limits: [0.0, 0.5]}
  - {name: wrist, theta: q, theta_offset: 0.1, d: 0.05, a: 0.2, alpha: 0.3, limits: [-2, 2]}
