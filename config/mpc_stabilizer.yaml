# lola_mpc_stabilizer (components/mpc_stabilizer/README.md): the predictive stabilizer of the
# paper (section IV), DESIGN.md section 6. Units in brackets.
mode: mpc                      # off | heuristic | mpc (compose run: the scenario's stabilizer.mode)
horizon_s: 0.8                 # T_opt [s], one step time (Fig. 7: 0.72 / 0.8 / 0.96)
euler_step_s: 0.003            # h [s]
apply_delay_ticks: 4           # L: the result of tick k applies from tick k + L [ticks]
heuristic_gain: 0.2            # k_1 of (21) in mode heuristic [-]: its best worst-direction envelope (README; 0.6 falls without a push)
initial_step_gain: 0.3         # k_1 of (21) for mpc's Delta L^0 [-] (the heuristic's before; the mpc's envelope was the same from 0.3 to 1.2)
freeze_before_touchdown_s: 0.1 # Delta L frozen this close to the touchdown [s]
max_step_offset: 0.15          # |Delta L| lateral outward, and sagittal while max_step_sagittal < 0 [m] (0.2 for both: 270 deg worse, README)
max_step_sagittal: 0.2         # |Delta L| sagittal [m]; < 0: max_step_offset (0.15 -> 0.2: in place 0 / 180 deg 19.5 / 25.2 -> 21.1 / 26.4 N s; Fig. 7's order moved from 87 to 105 N: README "The local stabilizer's torque caps")
max_step_inward: 0.03          # lateral Delta L towards the stance foot [m] (no leg crossing)
foot_rotation_gain: 0.0        # Delta c = -gain * predicted inclination at the touchdown [-] (mpc only; 0: README, 0.5 gains a little stepping in place but walking falls)
max_foot_rotation: 0.08        # [rad]
foot_height_gain: 0.0          # Delta z from the predicted inclination at the touchdown [-] (mpc only; 0: README, an early touchdown helps)
max_foot_height: 0.02          # [m]
predict_disturbance: false     # keep the observer's disturbance torque over the horizon
equilibrium_torque: none       # none | sagittal | lateral | both: the model holds the unmodified plan upright (a feed-forward torque; README: walking validation 4.7 -> 1.5, closed loop not better)
follow_step: false             # the step after the modified one lands moved by Delta L too, as the planner re-anchors it (README: envelope unchanged, walking worse)
parallel_directions: true      # the lateral direction solved on a second thread beside the sagittal one (same result, ~half the cycle on two free cores)
lateral_u_max: 0              # the lateral bound of u [m/s^2]; < 0: solver.u_max as sagittally (0: no lateral u; README "The CoM offset kept its rate": with it the lateral u and step chased each other after a sagittal push, push_in_place fell on seeds 2-3)
u_gate:                        # when u may act (README "Walking with the stabilizer": walking, the model's prediction error alone holds u at its bound until the robot falls)
  mode: walking                # never | walking (while the plan strides) | always: u's bound opens with the measured lean
  lean_begin_rad: 0.035        # |phi + rate_time_s phidot| where u's bound starts to open [rad] (2 deg)
  lean_full_rad: 0.07          # fully open [rad] (4 deg)
  rate_time_s: 0.1             # [s]
  walking_stride_m: 0.05       # the plan walks if the modified step and its foot's next one are farther apart [m]
engage:                        # when the mpc acts at all, per direction (README "Engaged by a push")
  mode: on_lean                # always | on_lean: no output until the measured lean exceeds its lean_rad
  sagittal_lean_rad: 0.02      # |phi + rate_time_s phidot| that engages the sagittal direction [rad] (1.1 deg)
  lateral_lean_rad: 0.045      # and the lateral one [rad] (2.6 deg; stepping in place it leans ~1 deg in single support)
  walking_sagittal_lean_rad: 0.035  # the sagittal bound while the plan walks (u_gate.walking_stride_m) [rad] (2.0 deg; walking at 0.3 m/s leans up to 1.8 deg by itself); < 0: sagittal_lean_rad
  walking_lateral_lean_rad: -1.0    # the lateral one; < 0: lateral_lean_rad (walking leans up to 2.0 deg sideways)
  rate_time_s: 0.1             # [s]
  hold_s: 1.6                  # engaged this long after the lean was last above its lean_rad [s] (two steps)
  together: true               # a lean above its bound in one direction engages both
  return_omega: 2.0            # disengaged, the CoM modification an engagement left returns to the plan (u = -w^2 dx - 2 w dxdot) [rad/s] (README "The CoM offset kept its rate": with 0 it drifted and the robot fell 3-7 s after a recovered push)
  late_step_s: 0.2             # a step that engages closer than this to its planned touchdown keeps where it is going [s] (README "The estimate's z": moved then, the landing foot dragged the robot; walking 180 deg 14.8 -> 26.3 N s)
nominal_gait:                  # the cost's reference: the model's prediction of the undisturbed gait from its learned state at this phase of the step (nominal_gait.hpp; README "The nominal gait as the cost's reference": no gain, so off)
  directions: none             # none | sagittal | lateral | both
  bin_s: 0.02                  # phase resolution [s]
  max_phase_s: 1.2             # longest time to touchdown kept [s]
  learning_rate: 0.2           # weight of a new sample [-]
  learn_below_rad: 0.035       # learned only below this lean deviation |dphi + rate_time_s dphidot| [rad] (2 deg)
  rate_time_s: 0.1             # [s]
time_mode: realtime            # --lockstep / --realtime override it
period_ticks: 20               # one solve per 20 ms
foot_mass_link: l_foot         # m_f = mass of this link's subtree (foot and toe, the body the sole is fixed to: as local_stabilizer_ik's body_mass_ratio); M from the model
estimate_stale_s: 0.005        # an older estimate: the hal's phi_m instead [s]
lockstep_wait_s: 2.0            # lockstep: the longest wait for the estimate and modification of a solve's tick [s] (below local_stabilizer_ik's 3 s, which waits for this solve; a dead producer is unmatched within the 2 s participant lease)
# The model of each direction (eq. (3)-(6)). Its masses and Theta come from the robot model
# (M, foot_mass_link; Theta of everything but the feet about its CoM: 6.44 / 7.00 kg m^2 for
# config/robot), not from here. The contact and stabilization figures are identified
# against the simulator (effective values of the whole robot with its local stabilization,
# not the sole's physical stiffness):
#   build/bin/lola_closed_loop --scenario config/scenarios/identify_model.yaml --no-observer --identify F
# fits them (coordinate search in log space from the values here) and writes a full config
# to F; `--validate` checks the prediction (ctest mpc.prediction_validation).
sagittal:
  contact_stiffness: 8349.89  # k_c [N/m]
  contact_damping: 13290.29      # d_c [N s/m]
  contact_rest_length: 0.0     # z_0 [m]
  stabilization_kp: 1118.51    # K_p [N m/rad]
  stabilization_kd: 242.25      # K_d [N m s/rad]
  stabilization_lever: 0.06067  # d_edge [m] (half the sole length: 0.11)
  gravity: 9.81
lateral:
  contact_stiffness: 25472.44
  contact_damping: 1386.83
  contact_rest_length: 0.0
  stabilization_kp: 530.08
  stabilization_kd: 1644.15
  stabilization_lever: 0.05     # d_edge [m] (half the sole width)
  gravity: 9.81
weights:                       # cost (2): Q, S on [z, phi, zdot, phidot, dx_b - Delta L, dxdot_b], R on u
  q_z: 0.0
  q_phi: 1000.0
  q_zd: 0.0
  q_phid: 10.0
  q_dx: 100.0
  q_dxd: 1.0
  s_z: 0.0
  s_phi: 100.0
  s_zd: 0.0
  s_phid: 10.0
  s_dx: 100.0
  s_dxd: 10.0
  r: 0.1
solver:
  max_iterations: 3            # the paper's 3
  u_max: 0.2                   # [m/s^2] (larger bounds make push recovery worse: README)
  parameter_weight: 1.0        # [s]
  trial_u: 1.0                 # [m/s^2]
  trial_p: 0.02                # [m]
  backtrack_factor: 0.5
  max_backtracks: 12
  armijo: 0.0001
  relative_tolerance: 1.0e-10
