# Competitive adsorption of oxy and chr on a circle R = 1 from a bulk held at
# C = 1 for both species, all rates 1 (paper section 4.3, eqs. 15-17, Fig. 5).
description: competitive adsorption on a circle (Adami et al. Fig. 5)
dimension: 2
dx: 0.05                        # length
domain:
  min: [-1.5, -1.5]             # length
  max: [1.5, 1.5]               # length
phases: [gas, solid]
geometry:
  - {shape: disk, center: [0, 0], radius: 1.0, phase: solid}   # length
species:
  - {name: oxy, diffusivity: {gas: 1.0}, initial: 1.0}   # length^2/time; mass/length^2
  - {name: chr, diffusivity: {gas: 1.0}, initial: 1.0}
interfaces:
  - name: surface
    phases: [gas, solid]
    model: competitive_langmuir
    slots: {oxy: oxy, chr: chr}
    parameters: {k1_oxy: 1, k2_oxy: 1, k1_chr: 1, k2_chr: 1}   # 1/(conc*time), 1/time
reservoirs:
  - name: bulk                  # "diffusion much faster than the surface reaction":
    region: {shape: all}        # the bulk is held at C = 1
    values: {oxy: 1.0, chr: 1.0}
time:
  end: 40.0                     # time
output:
  file: competitive-adsorption.h5
  reference: langmuir-kinetics  # the ODE of eqs. (15)-(16) at the held bulk
  every: 0.25                   # time
