dimension: 2
dx: 0.1
domain: {min: [0, 0], max: [1, 1]}
phases: [gas]
species: [{name: A, diffusivity: {gas: 1}, initial: 1}]
time: {end: 1, bulk: implicit}
