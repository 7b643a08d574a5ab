# A moving target: it circles in front of the robot; the agents reach it, then track it round by round.
target_mm: [900, -108, 800]
base: {x_mm: 0, y_mm: 0, theta: 0}
joints_q: [0, 0, 0, 0, 0, 0]
steps: [2, 10, 2]
trajectory: {type: circle, centre: [900, -108, 800], radius: 150, speed: 3, rounds: 400}
