dimension: 2
dx: 0.1
domain:
  min: [-1.5, -1.5, 0]
  max: [1.5, 1.5]
phases: [gas, solid]
geometry:
  - {shape: disk, center: [0, 0], radius: 0.5, phase: solid}
species:
  - name: A
    diffusivity: {gas: 1.0}
    initial: 0.0
interfaces:
  - name: wall
    phases: [gas, solid]
    model: langmuir
    slots: {species: A}
    parameters: {k1: 1.0, k2: 0.2}
time:
  end: 0.1
output:
  file: OUT.h5
