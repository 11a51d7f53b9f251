# The robot stands for 5 s with its drives holding the nominal posture (no walking
# controller yet: the device's standby). Nothing may fall.
description: "stand still for 5 s"
duration_s: 5.0
seed: 1
gait: {mode: stand}
terrain: {kind: flat}
stabilizer: {mode: off}
success: {no_fall: true, max_inclination_deg: 2.0}
