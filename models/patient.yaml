# The patient's soft tissue under the probe (sim/tissue.cpp) and breathing.
# Law: F_n = k d^n + lambda d^n d' (Hunt-Crossley), F_n >= 0; gel friction mu.
# SI units. docs/model-parameters.md gives the sources of these values.
abdomen:
  stiffness: 5443       # k [N/m^1.5]: 10 N at 15 mm
  exponent: 1.5         # n [-]
  damping: 2500         # lambda [N s/m^2.5]
  friction: 0.1         # mu, gel on skin [-]
chest:
  stiffness: 21500      # k [N/m^1.5]: 10 N at 6 mm (over the ribs)
  exponent: 1.5
  damping: 10000
  friction: 0.1
breathing:
  amplitude: 0.004      # peak-to-peak rise of the skin [m]
  rate: 0.25            # [Hz], 15 breaths per minute
slip_velocity: 0.01     # friction regularisation [m/s]
