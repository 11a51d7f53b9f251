# Who may write and read which topic on a secure bus (deploy/security/README.md): the ONE
# table the permissions documents are generated from (make-certs -> permissions.py) and the
# launcher's identity of each graph component (compose --secure). It is checked against what
# the nodes really create by every secure run (tests/integration/security): a node whose grant
# lacks a topic it uses cannot create that endpoint and dies at start. A grant a node does not
# use is not detected.
#
# Topics are written without the "rt/lola/" prefix. Each identity is one certificate
# (subject CN=<identity>, O=LOLA) and one permissions grant: it may publish exactly `publish`
# and subscribe exactly `subscribe`; everything else is denied (least privilege, taken from
# the Writer/Reader each node's source creates: components/*/src/node.cpp, simulator/,
# tools/scenario). `participant` is the participant name the node announces (its program
# name), which the test uses to tie a discovered endpoint to its identity.
prefix: rt/lola/
identities:
  sim:                 # lola_sim as the device (graphs/sim.yaml): the only device/state writer there
    participant: lola_sim
    publish: [device/state, sim/truth, health]
    subscribe: [device/command, sim/push, sim/control]
  robot:               # lola_sim as the robot behind the wire protocol (graphs/hw.yaml "sim"): no device topics on DDS
    participant: lola_sim
    publish: [sim/truth, health]
    subscribe: [sim/push, sim/control]
  bridge:              # lola_hardware_bridge: the device side of graphs/hw.yaml
    participant: lola_hardware_bridge
    publish: [device/state, health]
    subscribe: [device/command]
  hal:                 # the only device/command writer; the only control/joint_command reader
    participant: lola_hal
    publish: [sensors, device/command, health]
    subscribe: [device/state, control/joint_command]
  planner:             # tick source: config/planner.yaml tick_topic (rt/lola/sensors)
    participant: lola_planner
    publish: [plan, health]
    subscribe: [user/command, control/modification, sensors]
  observer:
    participant: lola_observer
    publish: [estimate, health]
    subscribe: [plan, control/modification, sensors]
  mpc:                 # lola_mpc_stabilizer
    participant: lola_mpc_stabilizer
    publish: [stabilizer, health]
    subscribe: [plan, control/modification, estimate, sensors]
  lsik:                # lola_local_stabilizer_ik: the only control/joint_command writer
    participant: lola_local_stabilizer_ik
    publish: [control/joint_command, control/modification, health]
    subscribe: [plan, stabilizer, estimate, sensors]
  record:              # lola_record: reads only
    participant: lola_record
    publish: [health]
    subscribe: [plan, control/modification, stabilizer, sensors, sim/truth, health]  # health: how far the device got (the drain at a stop)
  scenario:            # lola_scenario: the operator's commands and the test's pushes, and what it measures
    participant: lola_scenario
    publish: [user/command, sim/control, sim/push, health]
    subscribe: [sim/truth, plan, device/state, device/command, stabilizer]
  monitor:             # a read-only observer of the whole bus (tests, tools): writes nothing but health
    participant: lola_monitor
    publish: [health]
    subscribe: [device/state, device/command, control/joint_command, sensors, estimate, plan,
                control/modification, stabilizer, user/command, sim/push, sim/control, sim/truth, health]
  probe_ping:          # lola_bus_probe --role ping (graphs/probe.yaml): the bus latency with security
    participant: lola_bus_probe
    publish: [probe/ping, health]
    subscribe: [probe/pong]
  probe_pong:          # lola_bus_probe --role pong: echoes ping
    participant: lola_bus_probe
    publish: [probe/pong, health]
    subscribe: [probe/ping]
# The identity of a graph component where it is not the component's own name.
graphs:
  hw: {sim: robot}
  probe: {ping: probe_ping, pong: probe_pong}
