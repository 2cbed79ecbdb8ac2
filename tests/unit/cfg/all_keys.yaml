# Every optional key, each set away from its default (config_test.cpp checks where each one lands).
base: ../../../cfg/sim.yaml
deployment: sim
control:
  duration_s: 12.5
  mode: home
  speed_override: 0.2
  home_max_start_distance_rad: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]
  home_tolerance_rad: 0.002
  home_settle_s: 0.25
law:
  mode: paper
  apex_height_m: 0.6
  Kz: 4.1
  K_tilt_v: 0.2
  max_tilt_rad: 0.3
  intercept: false
  intercept_radius_m: 0.07
  intercept_min_time_s: 0.08
  intercept_descent: 0.5
  reach_aware: false
  reach_margin_m: 0.03
  rim_offset_m: 0.08
  paddle_floor_m: 0.1
  tilt_lever: true
  tilt_lever_accel_max_rad_s2: 3.0
ik:
  damping: 0.03
  damping_max: 0.25
  manipulability_min: 0.006
  K_null: 2.5
  stroke_synergy: false
  saturation: false
  saturation_horizon_s: 0.05
  intercept_posture: false
  intercept_K_null: 15.0
  position_margin_rad: 0.05
  velocity_scale: 0.9
  acceleration_scale: 0.8
estimator:
  gravity_mps2: 9.8
  process_accel_sigma: 0.6
  min_sigma_m: 0.0003
  gate_chi2: 11.3
  lost_after_s: 0.3
  reinit_after_rejections: 5
  impact_velocity_sigma: 0.4
  restitution_online: false
  restitution_window: 7
  restitution_min: 0.4
  restitution_max: 0.95
  drag_online: false
  drag_window: 21
  drag_min: -0.2
  drag_max: 0.8
supervisor:
  homing_speed_scale: 0.3
  homing_tolerance_rad: 0.006
  ball_lost_timeout_s: 0.35
  hold_duration_s: 0.6
  max_tracking_error_rad: 0.25
  arm_timeout_s: 0.06
  drop_height_m: 0.55
  drop_radius_m: 0.85
sim:
  engine: mujoco
  ball:
    air_density_kgpm3: 1.1
  plant:
    integrator: runge_kutta2
    integrator_accuracy: 0.002
    contact_steps: 30
    contact_stiffness_npm: 2.0e5
    servo_bandwidth_hz: 25
    servo_damping_ratio: 0.9
    servo_rate_hz: 2000
    hit_debounce_s: 0.004
    floor_z_m: -0.25
    armature: true
realtime:
  mode: enforce
  priority: 80
  cpu: 1
  lock_memory: false
recorder:
  cycles: 500
  dir: /tmp/juggler-recorder
