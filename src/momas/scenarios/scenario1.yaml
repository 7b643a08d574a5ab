# Thesis validation scenario 1 (docs/spec.md section 5): target inside the arm's current workspace.
scenario: 1
target_mm: [-330, -630, 1080]
base: {x_mm: 0, y_mm: 0, theta: 0}   # theta in deg (thesis units with --compat thesis)
joints_q: [0, 0, 0, 0, 0, 0]
