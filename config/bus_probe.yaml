# lola_bus_probe parameters (tools/bus_probe). Every key is optional; these are the defaults.
# Flags given on the command line override this file.
role: ping            # ping sends and measures, pong echoes
transport: shm        # shm: builtin transports (SHM between local processes), udp: UDPv4 only
qos: realtime         # realtime | lockstep | best_effort (see tools/bus_probe/README.md)
rate_hz: 1000         # send rate [Hz]
count: 5000           # samples to send, 0 = until SIGINT
warmup: 100           # first samples left out of the statistics
match_timeout_s: 20   # how long the ping waits for a pong [s]
drain_s: 0.5          # how long the ping waits for the last echoes [s]
stats_period_s: 0.5   # period of the STAT progress lines [s]
out: ""               # JSON result file (empty: none)
samples: ""           # CSV of every measured round trip (empty: none)
