# a NUL byte in a quoted string
dimension: 2
dx: 0.1
domain: {min: [0, 0], max: [1, 1]}
phases: [gas, solid]
species: [{name: A, diffusivity: {gas: 1}, initial: 1}]
time: {end: 0.01}
output: {file: "base\0.h5"}
