# Three wall models on the hollow cylinder a = 1 < r < b = 2 of the paper's
# section 4 (C = 1 held at r >= b and at t = 0, D = 0.1), each a sink at
# the inner wall r = a: a Robin wall (linear exchange towards Ceq = 0.5), a
# Langmuir wall (adsorption onto a finite number of sites) and a Neumann
# wall (a constant flux into the wall).
# Run: rdsph compare cases/compare-wall-models.yaml -o out/compare-walls
# (docs/comparing-models.md discusses the result).
description: Robin vs Langmuir vs Neumann walls on the hollow cylinder
dimension: 2
dx: 0.05
domain: {min: [-2.25, -2.25], max: [2.25, 2.25]}
phases: [gas, solid]
geometry:
  - {shape: disk, center: [0, 0], radius: 1.0, phase: solid}
species:
  - {name: A, diffusivity: {gas: 0.1}, initial: 1.0}
interfaces:
  - {name: wall, phases: [gas, solid], model: robin, slots: {species: A},
     parameters: {K: 1.0, Ceq: 0.5}}
reservoirs:
  - {name: outer, region: {shape: disk, center: [0, 0], radius: 2.0, invert: true},
     values: {A: 1.0}}
time: {end: 5.0}
output: {file: compare-walls.h5, times: [0.25, 0.5, 1, 1.5, 2, 3, 4, 5]}
variants:
  - name: robin                 # S = K (C - Ceq): the wall relaxes C towards Ceq = 0.5
    set: {}
  - name: langmuir              # S = k1 C (Gmax - G) - k2 G: uptake until the sites fill
    set:
      interfaces.wall.model: langmuir
      interfaces.wall.parameters: {k1: 1.0, k2: 0.2, Gmax: 0.5}
  - name: neumann               # S = q0: a fixed flux q0 into the wall, whatever C is
    set:
      interfaces.wall.model: neumann
      interfaces.wall.parameters: {q0: 0.1}
