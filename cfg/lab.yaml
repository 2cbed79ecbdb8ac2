# TEMPLATE for the real arm: the juggler on the real-time PC next to a KUKA LBR iiwa whose Sunrise
# cabinet runs an FRI joint-position overlay, and the real tracker over DDS. Passes
# `juggler --check-config cfg/lab.yaml`; edit the addresses, ports, period and interface for your
# cell before the first run (README.md, "Pointing cfg/lab.yaml at a real controller").
# The robot-side FRI application must use: send period = lab.fri.send_period_s, the client IP =
# this PC's address on the KONI port network, client port = lab.fri.local_port, control mode
# position, overlay type joint (FRIJointOverlay, ClientCommandMode POSITION).
base: sim.yaml
deployment: lab

control:
  duration_s: 60
  # A real arm is brought up one step at a time (README.md, "Bring-up modes"): hold first, then
  # `--mode home` (slow, in T1 with the enabling switch in hand; it checks no collisions), then
  # `--mode juggle` (AUT only). The command line's --mode overrides this.
  mode: hold

realtime:
  mode: enforce                     # the loop must get SCHED_FIFO and locked memory on the real arm
  priority: 90                      # drake-iiwa-driver's choice
  cpu: 1                            # an isolated core (isolcpus=1) on the real-time PC
  lock_memory: true

lab:
  fri:
    local_address: 192.170.10.1     # this PC's address on the KONI network (KUKA's usual subnet)
    local_port: 30200               # the client port configured in the FRI application
    controller_address: 192.170.10.2  # the Sunrise cabinet's KONI address
    controller_port: 30200          # its FRI port (KUKA: the same number as the client's)
    send_period_s: 0.002            # 2 ms: the common reliable choice at this rate (docs/protocol.md)
    framing: fri1                   # Sunrise.OS 1.x
    startup_guard_s: 0.25
    connect_timeout_s: 30           # wait this long for the robot application's first message
    command_expiry_s: 0.05
    tau_external_trip_Nm: [60, 60, 60, 30, 12, 12, 6]
  dds:
    domain: 0                       # the tracker's DDS domain
    config: dds/network.xml         # Cyclone XML for the tracker network (multicast discovery)
    interface: eth1                 # the NIC facing the tracker (put into the XML; the one bound)
    ball_topic: juggler/ball
    tracker_ids: [1]                # the tracker's id: samples from any other id are refused
    tracker_clock: estimate         # the tracker has its own clock: map stamps by offset and drift
