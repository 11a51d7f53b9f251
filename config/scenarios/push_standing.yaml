# A 60 N, 0.1 s push (6 N s) at the upper body of the standing robot, drives stiff, no
# balance control: what the stabilizers later have to beat. A stiff robot rocks on its soles
# and recovers from this one.
description: "6 N s push forward at the torso while standing, no balance control"
duration_s: 4.0
seed: 1
gait: {mode: stand}
pushes:
  - {start_s: 1.0, duration_s: 0.1, force_N: [60, 0, 0], link: torso, offset_m: [0, 0, 0]}
terrain: {kind: flat}
stabilizer: {mode: off}
success: {no_fall: true}
