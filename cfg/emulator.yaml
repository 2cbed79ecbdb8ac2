# juggler-emulator: plays the robot side of a `deployment: hil` run on this machine -- a KUKA
# Sunrise controller running an FRI joint-position overlay (our FriServer) over a Simbody plant
# stepped in real time, and the ball tracker (the camera model) publishing over Cyclone DDS.
# Pair it with `juggler --config cfg/hil-dds.yaml`. Every key: README.md ("juggler-emulator").
seed: 1                        # camera noise and dropouts, fault-injection draws

robot:
  model: iiwa7                 # the arm the plant simulates (cfg/robots/), as in the juggler's config

run:
  duration_s: 0                # 0: serve until SIGINT/SIGTERM; --duration overrides
  poll_interval_s: 0.0001      # how often answers are looked for between send periods (s)
  ball_release_after_s: 1.0    # one ball per session: held (unseen) until this long after each COMMANDING_ACTIVE entry
  ball_release_home_tolerance_rad: 0.02   # and until the arm stands at home (every joint within this, at rest); < 0: timer only
  keep_cpus_awake: false       # true: a SCHED_IDLE spinner per CPU (docs/protocol.md: on these VMs now it stalls both processes)
  # start_q_rad: [0, 1.0472, 0, -1.5708, 0, -1.0472, 0]   # the plant's start (rad); default the model's home

realtime:
  mode: try                    # off | try | enforce: SCHED_FIFO (+ mlockall), as the juggler's
  priority: 80
  cpu: -1                      # pin the loop to a CPU; -1: no pinning
  lock_memory: true

# The simulated world, the same section as cfg/sim.yaml's. Its period is the FRI send period
# (0.001, 0.002, 0.005 or 0.01 s); the juggler's hil.fri.send_period_s must match it.
sim:
  period_s: 0.001
  ball:
    start_position: [1.05, 0.15, 1.0]   # in the robot base frame (m)
    start_velocity: [0.0, 0.0, 0.0]     # (m/s)
    radius_m: 0.02
    mass_kg: 0.0027
    restitution: 0.85
    drag_coefficient: 0.47
  plant:
    integrator: runge_kutta2
    integrator_accuracy: 0.001
    armature: true             # the joints' reflected rotor inertia (docs/armature.md), as cfg/sim.yaml
  camera:
    rate_hz: 200
    latency_s: 0.010
    noise_m: 0.0015
    dropout_probability: 0.01

# The robot controller's FRI endpoint.
fri:
  address: 127.0.0.1           # the controller's own address and port
  port: 30201
  client_address: 127.0.0.1    # the FRI client (juggler) it sends to
  client_port: 30200
  framing: fri1                # fri1 (Sunrise 1.x: bare message) or fri2 (length + CRC-32)
  auto_start_commanding: true  # start the overlay once quality allows
  commanding_wait_periods: 20  # consistent COMMANDING_WAIT answers before COMMANDING_ACTIVE
  answer_timeout_s: 0.05       # silence (no valid answer) that ends commanding
  delta_slack: 1.0             # factor on the axis-delta check's velocity/acceleration limits
                               # (judged per robot period; 1: the limits, as a robot; > 1 only
                               # for experiments)
  operation_mode: AUT          # what every monitoring message reports: AUT, T1 or T2 (juggle is refused in T1/T2)
  quality:                     # our quality model (KUKA's is not public): docs/protocol.md
    window: 200
    min_samples: 20
    poor_after_silence_s: 0.05 # silence that drops quality to POOR at once

# The tracker's side of the ball topic (the juggler's hil.dds must match domain and topic).
dds:
  enabled: true
  domain: 0
  config: dds/loopback.xml     # Cyclone XML, relative to this file
  interface: lo
  ball_topic: juggler/ball
  tracker_id: 1

# Seeded fault injection, all off here; turn knobs with --set, e.g.
#   --set faults.fri.to_client.drop_probability=0.05 --set faults.ball.outage_at_s=10
faults:
  fri:
    command_at_fair: false     # keep commanding at quality FAIR (a KUKA controller stops below GOOD)
    fair_at_s: -1              # quality reads FAIR (at most) from this run time on (< 0: never)...
    fair_s: 0                  # ...for this long (s)
    to_client: {}              # robot -> client: drop/burst/delay/jitter/duplicate/reorder/corrupt/outage
    to_robot: {}               # client -> robot: drop/burst/corrupt/outage
  ball: {}                     # outage, stuck, outliers, backwards stamps, tracker restart
