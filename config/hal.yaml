# lola_hal parameters (components/hal). Every key is optional; these are the defaults.
time_mode: realtime        # realtime (newest-sample readers) | lockstep (reliable readers)
tick_s: 0.001              # device tick [s]
device_stale_s: 0.02       # no accepted device sample for this long: health STALE [s]
sensors:                   # device/state checks and conversion
  joint_position_margin: 0.1    # accepted beyond a joint's range [rad]
  joint_velocity_factor: 2.0    # accepted up to this x the speed limit
  max_angular_velocity: 35.0    # gyro range [rad/s]
  max_acceleration: 160.0       # accelerometer range [m/s^2]
  max_force: 6000.0             # FTS force range per axis [N]
  max_torque: 600.0             # FTS torque range per axis [N m]
  quaternion_tolerance: 0.01    # accepted | |q| - 1 |
  contact_on_force: 60.0        # sole normal force that makes contact [N]
  contact_off_force: 30.0       # ... and that ends it [N]
commands:                  # control/joint_command checks and the controller watchdog
  check:
    position_margin: 0.05       # clamp up to this far outside a joint's range, reject beyond [rad]
    velocity_factor: 1.5        # reject above this x the speed limit, clamp below
    max_age_ticks: 20           # reject commands older than this [ticks]
    max_lead_ticks: 2           # reject commands this far ahead [ticks]
  max_step_factor: 2.0          # reject a set point jump above this x speed limit x elapsed time ...
  max_step_margin: 0.005        # ... + this [rad]
  extrapolate_ticks: 5          # controller misses ridden through by extrapolation [ticks]
  damp_after_s: 1.0             # no controller command for this long: damp [s]
