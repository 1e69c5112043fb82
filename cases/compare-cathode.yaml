# Three chromium uptake mechanisms on the porous cathode of the paper's
# section 5 (Case 3 transport: D = 1, D_s = 0.1), at dx = 0.5 (64 x 64 x
# 32 = 131,072 particles) so that the three run in well under a minute:
#   langmuir     Cr adsorbs on free sites, eq. (18) (k1 = 1, k2 = 0.2,
#                Gmax = 1); oxygen diffuses but takes no part;
#   competitive  Cr and O compete for the same sites (competitive Langmuir,
#                eq. (15) and eq. (16), Cr on 3 sites, O on 2);
#   robin-sink   Cr is taken up irreversibly at a rate proportional to C
#                (Robin, Ceq = 0): an unlimited sink.
# C_Cr = 1 and C_O = 1 are held at the top (z = 16); the bottom is
# impermeable; the sides are symmetry planes.
# Run: rdsph compare cases/compare-cathode.yaml -o out/compare-cathode
# (docs/comparing-models.md discusses the result).
description: "porous cathode: Langmuir vs competitive Langmuir with oxygen vs a Robin sink"
dimension: 3
dx: 0.5
domain:
  min: [0, 0, 0]
  max: [32, 32, 16]
  boundaries:
    x-: symmetry
    x+: symmetry
    y-: symmetry
    y+: symmetry
    z-: no-flux
    z+: {fixed: {Cr: 1.0, O: 1.0}}
phases: [air, solid]
geometry:
  - {shape: porous, generator: spheres, porosity: 0.5, feature_size: 3.0, seed: 2011, phase: solid}
species:
  - {name: Cr, diffusivity: {air: 1.0}, initial: 0.0, surface_diffusivity: 0.1}
  - {name: O, diffusivity: {air: 1.0}, initial: 1.0, surface_diffusivity: 0.1}
interfaces:
  - name: surface
    phases: [air, solid]
    model: langmuir
    slots: {species: Cr}
    parameters: {k1: 1.0, k2: 0.2, Gmax: 1.0}
time:
  end: 8.0
output:
  file: compare-cathode.h5
  times: [1, 2, 4, 6, 8]
variants:
  - name: langmuir
    set: {}
  - name: competitive
    set:
      interfaces.surface.model: competitive_langmuir
      interfaces.surface.slots: {oxy: O, chr: Cr}
      interfaces.surface.parameters: {k1_oxy: 1.0, k2_oxy: 0.5, k1_chr: 1.0, k2_chr: 0.2}
  - name: robin-sink
    set:
      interfaces.surface.model: robin
      interfaces.surface.parameters: {K: 1.0, Ceq: 0.0}
