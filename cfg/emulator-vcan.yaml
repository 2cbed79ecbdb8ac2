# juggler-emulator with its tracker on vcan0 instead of DDS (the CAN protocol of cfg/can/ball.dbc).
# Pair it with `juggler --config cfg/hil-vcan.yaml`. The rest is cfg/emulator.yaml's; the period
# is 5 ms, the shortest at which the closed loop in the qemu VM (TCG, MuJoCo plant) juggled every
# run (docs/results.md, "The ball over CAN"); on a machine with real CAN or KVM use 1 ms.
base: emulator.yaml

sim:
  period_s: 0.005              # the FRI send period; hil.fri.send_period_s must match
  engine: mujoco               # under the VM's TCG Simbody runs 5-7x slower than real time

run:
  keep_cpus_awake: false       # in a TCG VM a spinning vCPU takes host time from the busy one

ball_transport: can
can:
  interface: vcan0
  id_base: 0x300
  tracker_id: 1
