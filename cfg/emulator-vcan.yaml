# juggler-emulator with its tracker on vcan0 instead of DDS (the CAN protocol of cfg/can/ball.dbc).
# Pair it with `juggler --config cfg/hil-vcan.yaml`. The rest is cfg/emulator.yaml's; the period
# is 10 ms, the one the qemu VM could hold (docs/results.md, "The ball over CAN").
base: emulator.yaml

sim:
  period_s: 0.01               # the FRI send period; hil.fri.send_period_s must match

run:
  keep_cpus_awake: false       # in a TCG VM a spinning vCPU takes host time from the busy one

ball_transport: can
can:
  interface: vcan0
  id_base: 0x300
  tracker_id: 1
