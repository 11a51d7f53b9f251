# compose envelope (deploy/launcher/envelope.py) and its LIPM bound (tools/envelope/lipm_bound.py),
# the figure scripts (tools/plot_push.py, plot_horizon.py, plot_modification.py,
# plot_envelope.py). Python 3 of Debian (/usr/bin/python3: numpy, matplotlib, yaml).
set(LOLA_PYTHON /usr/bin/python3)
set(envelope_env "SKIP_DEFAULT_XML_FILE=1;LOLA_COMPOSE_NO_BUILD=1;LOLA_BIN_DIR=$<TARGET_FILE_DIR:lola_sim>")

# The bound against a brute-force LIPM simulation; the search on made-up robots; the plots on
# synthetic runs.
add_test(NAME envelope.LipmBound COMMAND ${LOLA_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/lipm_bound_test.py)
set_tests_properties(envelope.LipmBound PROPERTIES LABELS unit TIMEOUT 120)
add_test(NAME envelope.Bisection COMMAND ${LOLA_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/bisection_test.py)
set_tests_properties(envelope.Bisection PROPERTIES LABELS unit TIMEOUT 60)
add_test(NAME envelope.Plots COMMAND ${LOLA_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/plots_test.py)
set_tests_properties(envelope.Plots PROPERTIES LABELS unit TIMEOUT 180)

# The quick envelope (two directions, stabilizer off, 10 N s): on the sim graph through compose
# run (one push step: about 7 runs of 7.5 s simulated, ~80 s; domain 100, RUN_SERIAL: a
# six-process 1 kHz graph), and with lola_closed_loop (the default two push steps, a few seconds).
add_test(NAME envelope.QuickGraph
         COMMAND ${LOLA_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/envelope_test.py --backend graph --push-steps 1 --domain 100)
set_tests_properties(envelope.QuickGraph PROPERTIES LABELS integration TIMEOUT 400 RUN_SERIAL TRUE
                     ENVIRONMENT "${envelope_env}")
add_test(NAME envelope.QuickClosedLoop
         COMMAND ${LOLA_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/envelope_test.py --backend closed_loop)
set_tests_properties(envelope.QuickClosedLoop PROPERTIES LABELS integration TIMEOUT 180
                     ENVIRONMENT "${envelope_env}")
