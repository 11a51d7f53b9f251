# The MPC's prediction model against the simulator (issue "Predictive stabilization"): over
# 0.8 s after each of four pushes while stepping in place, the predicted inclination's RMS
# error stays below 25 % of the excursion in the pushed direction (lola_closed_loop
# --validate: the real physics and controllers in one process, deterministic). On phi_m
# (--no-observer), as the model is identified: the robot with its local stabilization on the
# sensor (with the observer's estimate the worst window is 0.252; mpc_stabilizer README).
add_test(NAME mpc.prediction_validation
         COMMAND lola_closed_loop --scenario ${PROJECT_SOURCE_DIR}/config/scenarios/identify_model.yaml --validate --no-observer)
set_tests_properties(mpc.prediction_validation PROPERTIES LABELS integration TIMEOUT 180)

# The paper's Fig. 4 through `deploy/compose run` (push_in_place.yaml on the whole bus graph,
# lockstep): off falls, mpc recovers from the same pushes. Domains 97-98. RUN_SERIAL: eight processes at 1 kHz per run.
add_executable(fig4_test fig4_test.cpp)
target_link_libraries(fig4_test PRIVATE lola_test_support GTest::gtest GTest::gtest_main)
target_compile_definitions(fig4_test PRIVATE
  LOLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LOLA_BIN_DIR="$<TARGET_FILE_DIR:lola_sim>")
add_dependencies(fig4_test lola_sim lola_hal lola_planner lola_local_stabilizer_ik lola_record
                 lola_scenario lola_observer lola_mpc_stabilizer)
lola_target_warnings(fig4_test)
gtest_discover_tests(fig4_test PROPERTIES LABELS integration TIMEOUT 600 RUN_SERIAL TRUE
                     ENVIRONMENT "SKIP_DEFAULT_XML_FILE=1")

# --identify writes a config the loader takes: every fitted figure inside its range (on the
# walking pushes the fit once wrote a 10.9 m lever, out of [0, 1]); then a run with it.
add_test(NAME mpc.identification_writes_a_loadable_config
         COMMAND sh -c "\"$<TARGET_FILE:lola_closed_loop>\" --scenario \"${PROJECT_SOURCE_DIR}/config/scenarios/identify_model_walking.yaml\" --identify \"${CMAKE_CURRENT_BINARY_DIR}/identified_walking.yaml\" --no-observer > /dev/null && \"$<TARGET_FILE:lola_closed_loop>\" --scenario \"${PROJECT_SOURCE_DIR}/config/scenarios/stand.yaml\" --mpc-config \"${CMAKE_CURRENT_BINARY_DIR}/identified_walking.yaml\" > /dev/null")
set_tests_properties(mpc.identification_writes_a_loadable_config PROPERTIES LABELS integration TIMEOUT 180)

# One closed-loop ctest: python3 SCRIPT lola_closed_loop config/scenarios/SCENARIO
# (deterministic, integration, at most 300 s).
function(lola_closed_loop_test name script scenario)
  add_test(NAME ${name}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/${script}
                   $<TARGET_FILE:lola_closed_loop> ${PROJECT_SOURCE_DIR}/config/scenarios/${scenario})
  set_tests_properties(${name} PROPERTIES LABELS integration TIMEOUT 300)
endfunction()

# The paper's Fig. 7 ordering for one push (config/scenarios/fig7_push.yaml): max inclination
# with a 0.96 s horizon <= 0.8 s <= 0.72 s, no fall (lola_closed_loop, three runs, ~5 s).
lola_closed_loop_test(mpc.fig7_horizon_ordering fig7_order_test.py fig7_push.yaml)

# Walking 20 s at 0.3 m/s with mpc (config/scenarios/walk_forward.yaml, seeds 1-3): no fall,
# |inclination| < 5 deg (lola_closed_loop, ~5 s). It fell after 5-8 s before u_gate.
lola_closed_loop_test(mpc.walks_with_the_stabilizer walk_mpc_test.py walk_forward.yaml)

# lola_closed_loop runs the observer (the default, as in the graph; --no-observer: phi_m):
# push_in_place with mpc, no fall, a finite estimate in every row after 0.5 s, the inclination
# used closer to the truth than phi_m without it (two runs, ~8 s).
lola_closed_loop_test(mpc.closed_loop_runs_the_observer closed_loop_observer_test.py push_in_place.yaml)

# A recovered push stays recovered (push_in_place's forward push alone, mpc, 14 s, three
# seeds): no fall and the executed CoM back on the plan. The CoM modification the engagement
# left used to keep its rate once disengaged, and the robot fell 7 s after the push (~5 s).
lola_closed_loop_test(mpc.recovery_holds recovery_holds_test.py push_in_place.yaml)
