dimension: 2
dx: 0.1
domain: {min: [0, 0], max: [2, 2]}
phases: [gas, solid]
geometry: [{shape: disk, center: [1, 1], radius: 0.4, phase: solid}]
species:
  - {name: A, diffusivity: {gas: 1}, initial: 1}
  - {name: B, diffusivity: {gas: 1}, initial: 1}
  - {name: C, diffusivity: {gas: 1}, initial: 0}
interfaces: [{name: w, phases: [gas, solid], model: langmuir, slots: {species: A}}]
reactions:
  - {name: abc, phase: gas, model: bimolecular, slots: {a: A, b: B, c: C}, parameters: {k: 2.0}}
time: {end: 1, dt: 0.01, bulk: rkl2, exchange: coupled}
