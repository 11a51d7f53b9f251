# The MPC's prediction model against the simulator (issue "Predictive stabilization"): over
# 0.8 s after each of four pushes while stepping in place, the predicted inclination's RMS
# error stays below 25 % of the excursion in the pushed direction (lola_closed_loop
# --validate: the real physics and controllers in one process, deterministic).
add_test(NAME mpc.prediction_validation
         COMMAND lola_closed_loop --scenario ${PROJECT_SOURCE_DIR}/config/scenarios/identify_model.yaml --validate)
set_tests_properties(mpc.prediction_validation PROPERTIES LABELS integration TIMEOUT 180)
