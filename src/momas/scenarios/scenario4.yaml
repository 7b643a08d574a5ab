# Thesis validation scenario 4 (docs/spec.md section 5): precision: first of two very close targets.
scenario: 4
target_mm: [-2400, -63, 1325]
base: {x_mm: 0, y_mm: 0, theta: 0}   # theta in deg (thesis units with --compat thesis)
joints_q: [0, 87, 0, 0, 5, 0]
