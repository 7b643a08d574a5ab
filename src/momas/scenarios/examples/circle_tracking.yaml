# A moving target: it circles in front of the arm and the agents track it round by round.
target_mm: [432, -108, 600]
base: {x_mm: 0, y_mm: 0, theta: 0}
joints_deg: [0, 0, 0, 0, 0, 0]
trajectory: {type: circle, centre: [432, -108, 600], radius: 150, speed: 3, rounds: 400}
