# lola_hardware_bridge parameters (components/hardware_bridge). Every key is optional; these
# are the defaults. Flags (--listen, --robot, --link-*, --lockstep/--realtime) override them.
time_mode: realtime            # realtime (newest-sample device/command reader) | lockstep (reliable)
listen: 127.0.0.1:47801        # HOST:PORT the robot's STATE frames arrive on (bound)
robot: 127.0.0.1:47800         # HOST:PORT of the robot's command port; STATE frames only from it
stale_after_s: 0.1             # realtime: no fresh STATE frame for this long: health STALE [s]
lockstep_stale_after_s: 2.0    # lockstep: the same; the controller paces the robot [s]
late_after_s: 0.002            # realtime: a STATE frame this much later than the robot's pacing is late [s]; 0: off
command_wait_s: 0.0009         # after publishing STATE(k): wait this long for the command for k+1 [s]
lockstep_command_wait_s: 4.0   # the same in lockstep [s] (> local_stabilizer_ik's 3 s wait, < the robot emulator's 5 s lockstep timeout)
command_max_age_ticks: 20      # realtime: a command up to this much older than the tick wanted (the loop took > 1 tick) is still sent if newer than the last one [ticks]; 0: off
republish_after_s: 0.09        # a re-sent STATE frame of the tick published last goes out again only this long after [s]
faults:                        # injected into the COMMAND frames sent (tests only)
  drop: 0.0                    # fraction of frames not sent [0, 1]
  duplicate: 0.0               # fraction sent twice [0, 1]
  reorder: 0.0                 # fraction sent after the next one [0, 1]
  corrupt: 0.0                 # fraction with one bit flipped [0, 1]
  delay_ms: 0.0                # added delay of every frame [ms]
  reorder_hold_ms: 2.0         # a held frame goes out after this at the latest [ms]
  seed: 1                      # of the fault draws
