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
# The ultrasound image (sim/ultrasound.hpp, docs/ultrasound.md; sources of every value in
# docs/model-parameters.md, "The patient's inside"). A scenario turns it on with
# `patient: {imaging: {enabled: true, probe: convex}}`: then log.csv gets the columns
# us_coupled and us_view_<organ> after `fault`, and --video the picture.
imaging:
  enabled: false
  probe: convex          # the probe on the arm: convex (abdomen) or phased (heart)
  # The scan plane is the x_P-y_P plane of the tip frame P: beams along x_P (out of the
  # face), the array along y_P; the face's centre is P.
  convex:                # curvilinear abdominal probe
    frequency_mhz: 3.5
    sector_deg: 65
    depth: 0.16          # [m] below the face
    radius: 0.05         # [m] the face's radius of curvature
    lines: 128
    samples: 320
    coupling_indentation: 0.0005   # [m] a face element images when this deep in the skin
  phased:                # cardiac phased array
    frequency_mhz: 2.5
    sector_deg: 90
    depth: 0.16
    aperture: 0.02       # [m] along y_P
    lines: 128
    samples: 320
    coupling_indentation: 0.0005
  tgc_attenuation: 0.5   # [dB/(cm MHz)] the time-gain compensation undoes this much
  dynamic_range_db: 60   # log compression: 0..255 spans this
  gain_db: -24           # liver's mean echo at the face, below white
  specular_gain: 100     # boundary echo / reflection coefficient
  speckle_cell: 0.0008   # [m] one Rayleigh amplitude per cube of this side
  width: 256             # [px]
  height: 256
  log_rate: 30           # [Hz] us_* log columns computed at this rate, held between
# The inside, in the torso frame T (the MJCF body "patient"): x to the patient's right, y
# towards the feet, z anterior (up, supine). Shapes at exhalation; each moves by
# breathing_shift_mm at full inhalation (in proportion between). A later shape wins where
# shapes overlap. Outside every shape, inside the skin: `background`.
anatomy:
  background: soft_tissue
  tissues:               # attenuation [dB/(cm MHz)], impedance [MRayl], density [1/mm^3]
    soft_tissue: {echogenicity: 0.4, scatterer_density: 10, attenuation: 0.54, impedance: 1.63, reflector: false, anechoic: false}
    liver:       {echogenicity: 1.0, scatterer_density: 20, attenuation: 0.5, impedance: 1.65, reflector: false, anechoic: false}
    kidney:      {echogenicity: 0.8, scatterer_density: 20, attenuation: 1.0, impedance: 1.62, reflector: false, anechoic: false}
    myocardium:  {echogenicity: 0.8, scatterer_density: 15, attenuation: 0.52, impedance: 1.70, reflector: false, anechoic: false}
    bile:        {echogenicity: 0.0, scatterer_density: 0, attenuation: 0.05, impedance: 1.52, reflector: false, anechoic: true}
    blood:       {echogenicity: 0.0, scatterer_density: 0, attenuation: 0.18, impedance: 1.61, reflector: false, anechoic: true}
    bone:        {echogenicity: 1.5, scatterer_density: 20, attenuation: 20.0, impedance: 7.8, reflector: true, anechoic: false}
  organs:
    - {name: liver, view: liver, tissue: liver, shape: ellipsoid, center_mm: [60, 120, 90], semi_axes_mm: [100, 110, 70], euler_deg: [0, 0, 0], breathing_shift_mm: [0, 12, 0]}   # right upper quadrant
    - {name: gallbladder, view: gallbladder, tissue: bile, shape: ellipsoid, center_mm: [30, 205, 100], semi_axes_mm: [16, 42, 16], euler_deg: [-15, 0, 30], breathing_shift_mm: [0, 12, 0]}   # under the liver, fundus caudal
    - {name: kidney_right, view: kidney_right, tissue: kidney, shape: ellipsoid, center_mm: [75, 210, 35], semi_axes_mm: [28, 55, 24], euler_deg: [0, 0, 15], breathing_shift_mm: [0, 8, 0]}   # retroperitoneal
    - {name: aorta, view: aorta, tissue: blood, shape: capsule, from_mm: [-20, 0, 75], to_mm: [-20, 330, 75], radius_mm: 12, breathing_shift_mm: [0, 0, 0]}   # left of the spine
    - {name: spine, view: spine, tissue: bone, shape: capsule, from_mm: [0, -300, 16], to_mm: [0, 360, 16], radius_mm: 22, breathing_shift_mm: [0, 0, 0]}   # vertebral bodies
    - {name: rib_r9_0, view: rib, tissue: bone, shape: capsule, from_mm: [30, 60, 122], to_mm: [100, 120, 125], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_r9_1, view: rib, tissue: bone, shape: capsule, from_mm: [100, 120, 125], to_mm: [155, 180, 64], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_r10_0, view: rib, tissue: bone, shape: capsule, from_mm: [60, 100, 142], to_mm: [125, 160, 114], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_r10_1, view: rib, tissue: bone, shape: capsule, from_mm: [125, 160, 114], to_mm: [160, 230, 45], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_l9_0, view: rib, tissue: bone, shape: capsule, from_mm: [-30, 60, 122], to_mm: [-100, 120, 125], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_l9_1, view: rib, tissue: bone, shape: capsule, from_mm: [-100, 120, 125], to_mm: [-155, 180, 64], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_l10_0, view: rib, tissue: bone, shape: capsule, from_mm: [-60, 100, 142], to_mm: [-125, 160, 114], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_l10_1, view: rib, tissue: bone, shape: capsule, from_mm: [-125, 160, 114], to_mm: [-160, 230, 45], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: myocardium, view: heart, tissue: myocardium, shape: ellipsoid, center_mm: [-30, -120, 130], semi_axes_mm: [55, 60, 45], euler_deg: [0, 0, 35], breathing_shift_mm: [0, 4, 0]}   # the heart, apex left
    - {name: left_ventricle, view: heart, tissue: blood, shape: ellipsoid, center_mm: [-42, -108, 125], semi_axes_mm: [20, 38, 20], euler_deg: [0, 0, 35], breathing_shift_mm: [0, 4, 0]}
    - {name: right_ventricle, view: heart, tissue: blood, shape: ellipsoid, center_mm: [-8, -118, 152], semi_axes_mm: [24, 34, 11], euler_deg: [0, 0, 35], breathing_shift_mm: [0, 4, 0]}
    - {name: left_atrium, view: heart, tissue: blood, shape: ellipsoid, center_mm: [-20, -152, 108], semi_axes_mm: [20, 20, 17], euler_deg: [0, 0, 35], breathing_shift_mm: [0, 4, 0]}
    - {name: right_atrium, view: heart, tissue: blood, shape: ellipsoid, center_mm: [17, -148, 125], semi_axes_mm: [19, 22, 19], euler_deg: [0, 0, 35], breathing_shift_mm: [0, 4, 0]}
    - {name: sternum, view: rib, tissue: bone, shape: box, center_mm: [0, -170, 207], half_sizes_mm: [18, 110, 6], euler_deg: [0, 0, 0], breathing_shift_mm: [0, 0, 0]}   # counted with the ribs
    - {name: rib_chest_r265_0, view: rib, tissue: bone, shape: capsule, from_mm: [20, -265, 164], to_mm: [80, -261, 144], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_r265_1, view: rib, tissue: bone, shape: capsule, from_mm: [80, -261, 144], to_mm: [145, -257, 66], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_l265_0, view: rib, tissue: bone, shape: capsule, from_mm: [-20, -265, 164], to_mm: [-80, -261, 144], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_l265_1, view: rib, tissue: bone, shape: capsule, from_mm: [-80, -261, 144], to_mm: [-145, -257, 66], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_r230_0, view: rib, tissue: bone, shape: capsule, from_mm: [20, -230, 186], to_mm: [80, -226, 167], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_r230_1, view: rib, tissue: bone, shape: capsule, from_mm: [80, -226, 167], to_mm: [145, -222, 104], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_l230_0, view: rib, tissue: bone, shape: capsule, from_mm: [-20, -230, 186], to_mm: [-80, -226, 167], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_l230_1, view: rib, tissue: bone, shape: capsule, from_mm: [-80, -226, 167], to_mm: [-145, -222, 104], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_r195_0, view: rib, tissue: bone, shape: capsule, from_mm: [20, -195, 199], to_mm: [80, -191, 180], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_r195_1, view: rib, tissue: bone, shape: capsule, from_mm: [80, -191, 180], to_mm: [145, -187, 122], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_l195_0, view: rib, tissue: bone, shape: capsule, from_mm: [-20, -195, 199], to_mm: [-80, -191, 180], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_l195_1, view: rib, tissue: bone, shape: capsule, from_mm: [-80, -191, 180], to_mm: [-145, -187, 122], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_r160_0, view: rib, tissue: bone, shape: capsule, from_mm: [20, -160, 205], to_mm: [80, -156, 185], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_r160_1, view: rib, tissue: bone, shape: capsule, from_mm: [80, -156, 185], to_mm: [145, -152, 128], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_l160_0, view: rib, tissue: bone, shape: capsule, from_mm: [-20, -160, 205], to_mm: [-80, -156, 185], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_l160_1, view: rib, tissue: bone, shape: capsule, from_mm: [-80, -156, 185], to_mm: [-145, -152, 128], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_r125_0, view: rib, tissue: bone, shape: capsule, from_mm: [20, -125, 203], to_mm: [80, -121, 183], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_r125_1, view: rib, tissue: bone, shape: capsule, from_mm: [80, -121, 183], to_mm: [145, -117, 123], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_l125_0, view: rib, tissue: bone, shape: capsule, from_mm: [-20, -125, 203], to_mm: [-80, -121, 183], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_l125_1, view: rib, tissue: bone, shape: capsule, from_mm: [-80, -121, 183], to_mm: [-145, -117, 123], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_r90_0, view: rib, tissue: bone, shape: capsule, from_mm: [20, -90, 195], to_mm: [80, -86, 173], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_r90_1, view: rib, tissue: bone, shape: capsule, from_mm: [80, -86, 173], to_mm: [145, -82, 107], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_l90_0, view: rib, tissue: bone, shape: capsule, from_mm: [-20, -90, 195], to_mm: [-80, -86, 173], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_l90_1, view: rib, tissue: bone, shape: capsule, from_mm: [-80, -86, 173], to_mm: [-145, -82, 107], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_r55_0, view: rib, tissue: bone, shape: capsule, from_mm: [20, -55, 178], to_mm: [80, -51, 153], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_r55_1, view: rib, tissue: bone, shape: capsule, from_mm: [80, -51, 153], to_mm: [145, -47, 72], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_l55_0, view: rib, tissue: bone, shape: capsule, from_mm: [-20, -55, 178], to_mm: [-80, -51, 153], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
    - {name: rib_chest_l55_1, view: rib, tissue: bone, shape: capsule, from_mm: [-80, -51, 153], to_mm: [-145, -47, 72], radius_mm: 6, breathing_shift_mm: [0, 0, 0]}
