# The paper's next step (section 6) on the porous Case 1 structure:
# oxygen and chromium vapour enter through the top face at prescribed
# fluxes, compete for the cathode's sites, and adsorbed chromium deposits
# irreversibly (promoted by oxygen), blocking the sites it covers.  The
# deposit is a surface-only species; the chemistry is the shipped model
# chromium_poisoning (docs/chemistry.md).  Two variants compare the run
# with and without surface diffusion of adsorbed chromium:
#   rdsph compare cases/cathode-poisoning.yaml -o out/cathode
# (tools/cathode-study draws the deposit and coverage along z).  dx = 0.5
# (131,072 particles) keeps the study to about a minute on 2 cores.
description: "porous cathode: O2 and Cr compete for sites, Cr deposits and blocks them"
dimension: 3
dx: 0.5                           # length
domain:
  min: [0, 0, 0]                  # length
  max: [32, 32, 16]               # length
  boundaries:
    x-: symmetry
    x+: symmetry
    y-: symmetry
    y+: symmetry
    z-: no-flux                   # the electrolyte side: impermeable
    z+: {flux: {oxy: 0.5, chr: 0.05}}   # inflow at the top, mass/(length^2 time)
phases: [air, solid]
geometry:
  - {shape: porous, generator: spheres, porosity: 0.5, feature_size: 3.0, seed: 2011, phase: solid}
species:
  - name: oxy
    diffusivity: {air: 10.0}      # length^2/time; insoluble in the solid
    initial: 0.2                  # mass/length^3
    initial_surface: 0.0          # mass/length^2
  - name: chr
    diffusivity: {air: 1.0}       # chromium vapour diffuses slower
    initial: 0.0
    initial_surface: 0.0
    surface_diffusivity: 0.0      # the 'surface-diffusion' variant sets 0.1
  - name: dep
    surface_only: true            # the deposit: on the surface alone
    initial_surface: 0.0
interfaces:
  - name: surface
    phases: [air, solid]
    model: chromium_poisoning
    slots: {oxy: oxy, chr: chr, dep: dep}
    parameters: {k1o: 1.0, k2o: 1.0, k1c: 2.0, k2c: 0.2, kdep: 0.5, Ko: 0.5, Gmax: 1.0, beta: 1.0}
time:
  end: 8.0                        # time
output:
  file: cathode-poisoning.h5
  times: [2, 4, 8]                # time
variants:
  - {name: no-surface-diffusion, set: {}}
  - {name: surface-diffusion, set: {species.chr.surface_diffusivity: 0.1}}
