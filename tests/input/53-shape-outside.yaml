# a disk wholly outside the domain
dimension: 2
dx: 0.1
domain: {min: [0, 0], max: [1, 1]}
phases: [gas, solid]
geometry: [{shape: disk, center: [5, 5], radius: 0.2, phase: solid}]
species: [{name: A, diffusivity: {gas: 1.0}, initial: 1}]
interfaces:
  - {name: w1, phases: [gas, solid], model: langmuir, slots: {species: A}}
time: {end: 0.01}
