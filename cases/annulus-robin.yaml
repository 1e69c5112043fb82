# Hollow cylinder a = 1 < r < b = 2, C = 1 held at r >= b, C = 0 at t = 0,
# linear exchange S = K (C - Ceq), K = 1, Ceq = 0.5 at the inner wall (paper
# section 4.2, Fig. 4).
description: hollow cylinder with a Robin inner wall (Adami et al. Fig. 4)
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
    diffusivity: {gas: 0.1}   # length^2/time; insoluble in the solid
    initial: 0.0              # mass/length^2
interfaces:
  - name: wall
    phases: [gas, solid]
    model: robin
    slots: {species: A}
    parameters: {K: 1.0, Ceq: 0.5}   # K: length/time; Ceq: mass/length^2
reservoirs:
  - name: outer               # C = C0 held at r >= b (the boundary is placed at r = b exactly)
    region: {shape: disk, center: [0, 0], radius: 2.0, invert: true}
    values: {A: 1.0}          # mass/length^2
time:
  end: 5.0                    # time
output:
  file: annulus-robin.h5
  reference: hollow-cylinder     # the analytic solution rides along in the output
  times: [0.1, 0.5, 1.0, 5.0] # time
