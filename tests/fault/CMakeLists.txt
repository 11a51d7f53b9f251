# Fault tests: kill*/ (fault injection), bad_input*/ (bad configs and messages).
add_subdirectory(kill)
add_subdirectory(bad_input)
add_subdirectory(two_hosts)
