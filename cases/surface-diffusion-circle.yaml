# Surface diffusion alone on a circle R = 1: Gamma = 1 + 0.5 cos(theta)
# decays as one mode at the Laplace-Beltrami rate D_s/R^2 (no exchange, no
# bulk diffusion; a validation of eqs. 8-11).
description: surface diffusion of a cos(theta) mode on a circle
dimension: 2
dx: 0.05                        # length
domain:
  min: [-1.5, -1.5]             # length
  max: [1.5, 1.5]
phases: [out, in]
geometry:
  - {shape: disk, center: [0, 0], radius: 1.0, phase: in}   # length
species:
  - name: A
    diffusivity: {out: 0, in: 0}            # soluble but immobile: a two-sided band
    initial: 0
    surface_diffusivity: 0.1                # length^2/time
    initial_surface: "1 + 0.5*cos(theta)"   # mass/length
interfaces:
  - {name: circle, phases: [out, in], model: noflux, slots: {species: A}}
time:
  end: 5.0                      # time
output:
  file: surface-diffusion-circle.h5
  every: 0.25                   # time
