# a porous feature far below the particle spacing
dimension: 2
dx: 0.1
domain: {min: [0, 0], max: [1, 1]}
phases: [gas, solid]
species: [{name: A, diffusivity: {gas: 1}, initial: 1}]
time: {end: 0.01}
geometry: [{shape: porous, generator: spheres, porosity: 0.5, feature_size: 1e-300, phase: solid}]
