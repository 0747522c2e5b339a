# Parameters of the ReMeDi arm that are not geometry (models/remedi_arm.urdf has that).
# Angles in degrees here, converted to rad once when the file is read.
# docs/model-parameters.md explains how each value was chosen.

# Init pose (GoTo Init Pose): probe tip about 5 cm above the abdomen, probe axis pointing
# down at it, elbow up, every joint at least 62 deg from its limits.
q_init_deg: [-16.0, 19.0, 11.0, -52.0, 4.0, -57.0, -98.0]

# Parking pose: the arm folded upright beside the robot, clear of the bed and the patient,
# where the assistant locks it (ArmSecured). The home switches sit 3 deg from it.
q_park_deg: [-90.0, 70.0, 0.0, -140.0, 0.0, -40.0, 0.0]
