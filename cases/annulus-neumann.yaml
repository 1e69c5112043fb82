# Hollow cylinder a = 1 < r < b = 2, C = 1 held at r >= b, C = 0 at t = 0,
# constant flux q0 = 0.1 into the inner wall (paper section 4.1, Fig. 3).
description: hollow cylinder with a Neumann inner wall (Adami et al. Fig. 3)
dimension: 2
dx: 0.05                      # length; 20 particles across the annulus
domain:
  min: [-2.25, -2.25]         # length
  max: [2.25, 2.25]           # length
phases: [gas, solid]          # the first phase fills the domain
geometry:
  - {shape: disk, center: [0, 0], radius: 1.0, phase: solid}   # radius: length
species:
  - name: A
    diffusivity: {gas: 1.0}   # length^2/time; insoluble in the solid
    initial: 0.0              # mass/length^2
    allow_negative: true      # a constant-flux sink has no positivity: the exact
                              # solution is negative at the wall for t < 0.076
interfaces:
  - name: wall
    phases: [gas, solid]
    model: neumann
    slots: {species: A}
    parameters: {q0: 0.1}     # mass/(length*time), from the bulk into the wall
reservoirs:
  - name: outer               # C = C0 held at r >= b (the boundary is placed at r = b exactly)
    region: {shape: disk, center: [0, 0], radius: 2.0, invert: true}
    values: {A: 1.0}          # mass/length^2
time:
  end: 1.0                    # time
output:
  file: annulus-neumann.h5
  reference: hollow-cylinder     # the analytic solution rides along in the output
  times: [0.1, 0.5, 1.0]      # time
