# Chromium poisoning of a porous SOFC cathode section, Case 2: amplified surface diffusion
# (paper section 5, Table 1: D_s = 1.0, D = 1.0), Langmuir eq. (18) with
# k1 = 1, k2 = 0.2, Gmax = 1; C = 1 held at the top (z = 16), symmetry planes
# at the sides, an impermeable bottom.  32 x 32 x 16 at dx = 0.25: 1,048,576
# particles.  The paper's structure is a PNNL micrograph we do not have; a
# seeded overlapping-sphere structure of similar porosity stands in for it
# (replace the geometry entry by {shape: image, ...} to use a real one).
description: "porous cathode, Case 2 - amplified surface diffusion (D_s = 1.0, D = 1.0)"
dimension: 3
dx: 0.25                          # length
domain:
  min: [0, 0, 0]                  # length
  max: [32, 32, 16]               # length
  boundaries:
    x-: symmetry
    x+: symmetry
    y-: symmetry
    y+: symmetry
    z-: no-flux                   # impermeable bottom
    z+: {fixed: {Cr: 1.0}}        # C_inf = 1 at the top, mass/length^3
phases: [air, solid]
geometry:
  - {shape: porous, generator: spheres, porosity: 0.5, feature_size: 3.0, seed: 2011, phase: solid}
species:
  - name: Cr
    diffusivity: {air: 1.0}        # length^2/time; insoluble in the solid
    initial: 0.0                  # mass/length^3
    surface_diffusivity: 1.0       # length^2/time
    initial_surface: 0.0          # mass/length^2
interfaces:
  - name: surface
    phases: [air, solid]
    model: langmuir
    slots: {species: Cr}
    parameters: {k1: 1.0, k2: 0.2, Gmax: 1.0}   # 1/(conc*time), 1/time, mass/length^2
time:
  end: 8.0                        # time
output:
  file: porous-case2.h5
  times: [1, 2, 4, 8]             # time
