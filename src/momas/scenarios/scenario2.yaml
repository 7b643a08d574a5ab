# Thesis validation scenario 2 (docs/spec.md section 5): the base must travel.
scenario: 2
target_mm: [-4260, 0, 665]
base: {x_mm: 0, y_mm: 0, theta: 0}   # theta in deg (thesis units with --compat thesis)
joints_q: [0, 0, 0, 0, 0, 0]
