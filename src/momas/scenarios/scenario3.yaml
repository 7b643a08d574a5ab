# Thesis validation scenario 3 (docs/spec.md section 5): starts from another arm configuration.
scenario: 3
target_mm: [-2408, -108, 1472]
base: {x_mm: 0, y_mm: 0, theta: 0}   # theta in deg (thesis units with --compat thesis)
joints_q: [0, 60, 0, 0, 32, 0]
