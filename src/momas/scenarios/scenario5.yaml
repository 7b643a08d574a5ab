# Thesis validation scenario 5 (docs/spec.md section 5): precision: second of two very close targets.
scenario: 5
target_mm: [-2400, -67, 1320]
base: {x_mm: 0, y_mm: 0, theta: 0}   # theta in deg (thesis units with --compat thesis)
joints_q: [0, 87, 0, 0, 5, 0]
