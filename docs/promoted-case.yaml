description: a disk where adsorbed B promotes A
dimension: 2
dx: 0.05
domain: {min: [-1.5, -1.5], max: [1.5, 1.5]}
phases: [gas, solid]
geometry:
  - {shape: disk, center: [0, 0], radius: 0.6, phase: solid}
species:
  - {name: A, diffusivity: {gas: 1.0}, initial: 1.0}
  - {name: B, diffusivity: {gas: 0.5}, initial: 0.5}
interfaces:
  - name: catalyst
    phases: [gas, solid]
    model: ./promoted.so
    slots: {a: A, b: B}
    parameters: {K: 6.0}
time: {end: 2.0}
output: {file: reaction.h5, times: [0.5, 1, 2]}
