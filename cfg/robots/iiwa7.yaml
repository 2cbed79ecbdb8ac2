# KUKA LBR iiwa 7 R800 — the paper's arm.
# Kinematics and inertias from Drake's public model iiwa7_no_collision.sdf (link frames given there
# at q = 0 in the base frame, converted here to parent-relative origins; every joint turns about its
# child link's z axis). Position, velocity and torque limits are KUKA's published values, not Drake's
# placeholders (10 rad/s, 300 N m). KUKA publishes no acceleration limits for the iiwa 7. Two public
# sets exist: Drake's iiwa 14 values (iiwa14_no_collision.sdf, drake:acceleration: 8.57 8.57 8.74
# 11.36 12.23 15.72 15.72 rad/s^2, which this file used before issue 19) and Drake's iiwa 7 values
# (RobotLocomotion/models iiwa_description/sdf/iiwa7_no_collision.sdf, drake:acceleration: 8.65
# 5.44 5.69 11.01 11.78 13.76 13.17, estimates scaled through M^-1 tau, not measurements). Each
# joint takes the lower of the two (docs/posture.md): A1 from the iiwa 14 set, A2-A7 from the iiwa 7's.
# armature_kgm2: reflected rotor inertia at each joint (gear ratio^2 x motor rotor inertia). KUKA
# publishes no rotor inertias: these are estimates, an order of magnitude, from a ~1:160 harmonic
# drive and rotor inertias of 0.4-3e-5 kg m^2 typical of frameless servo motors of the joint's
# torque class (docs/armature.md). The plant adds them to each joint's own inertia.
name: iiwa7
base:          # fixed to the world; its inertia does not enter the dynamics
  mass_kg: 3.863
  com_m: [0.0, 0.0, 0.07]
  inertia_kgm2: [0.02, 0.02, 0.02]
joints:
  - name: A1
    origin_xyz_m: [0.0, 0.0, 0.1575]
    origin_rpy_rad: [0.0, 0.0, 0.0]
    axis: [0, 0, 1]
    position_limit_deg: 170
    velocity_limit_deg_s: 98
    acceleration_limit_rad_s2: 8.57
    torque_limit_Nm: 176
    armature_kgm2: 0.5
    link: {mass_kg: 2.7025, com_m: [0.0, -0.0347, 0.113], inertia_kgm2: [0.0171, 0.0163, 0.006]}
  - name: A2
    origin_xyz_m: [0.0, 0.0, 0.183]
    origin_rpy_rad: [1.5707963267948966, 0.0, -3.141592653589793]
    axis: [0, 0, 1]
    position_limit_deg: 120
    velocity_limit_deg_s: 98
    acceleration_limit_rad_s2: 5.44
    torque_limit_Nm: 176
    armature_kgm2: 0.5
    link: {mass_kg: 2.7258, com_m: [0.0, 0.0668, 0.0344], inertia_kgm2: [0.017, 0.0162, 0.0061]}
  - name: A3
    origin_xyz_m: [0.0, 0.184, 0.0]
    origin_rpy_rad: [1.5707963267948966, 0.0, 3.141592653589793]
    axis: [0, 0, 1]
    position_limit_deg: 170
    velocity_limit_deg_s: 100
    acceleration_limit_rad_s2: 5.69
    torque_limit_Nm: 110
    armature_kgm2: 0.3
    link: {mass_kg: 3.175, com_m: [0.0, 0.0296, 0.1265], inertia_kgm2: [0.025, 0.0238, 0.0076]}
  - name: A4
    origin_xyz_m: [0.0, 0.0, 0.2155]
    origin_rpy_rad: [1.5707963267948966, 0.0, 0.0]
    axis: [0, 0, 1]
    position_limit_deg: 120
    velocity_limit_deg_s: 130
    acceleration_limit_rad_s2: 11.01
    torque_limit_Nm: 110
    armature_kgm2: 0.3
    link: {mass_kg: 2.73, com_m: [0.0, 0.067, 0.034], inertia_kgm2: [0.017, 0.0162, 0.0061]}
  - name: A5
    origin_xyz_m: [0.0, 0.184, 0.0]
    origin_rpy_rad: [1.5707963267948966, 0.0, -3.141592653589793]
    axis: [0, 0, 1]
    position_limit_deg: 170
    velocity_limit_deg_s: 140
    acceleration_limit_rad_s2: 11.78
    torque_limit_Nm: 110
    armature_kgm2: 0.3
    link: {mass_kg: 1.69, com_m: [0.0001, 0.021, 0.076], inertia_kgm2: [0.01, 0.0087, 0.00449]}
  - name: A6
    origin_xyz_m: [0.0, 0.0, 0.2155]
    origin_rpy_rad: [1.5707963267948966, 0.0, 0.0]
    axis: [0, 0, 1]
    position_limit_deg: 120
    velocity_limit_deg_s: 180
    acceleration_limit_rad_s2: 13.76
    torque_limit_Nm: 40
    armature_kgm2: 0.1
    link: {mass_kg: 1.8, com_m: [0.0, 0.0026, 0.0005], inertia_kgm2: [0.0051, 0.0049, 0.0035]}
  - name: A7
    origin_xyz_m: [0.0, 0.0805, 0.0]
    origin_rpy_rad: [1.5707963267948966, 0.0, 3.141592653589793]
    axis: [0, 0, 1]
    position_limit_deg: 175
    velocity_limit_deg_s: 180
    acceleration_limit_rad_s2: 13.17
    torque_limit_Nm: 40
    armature_kgm2: 0.1
    link: {mass_kg: 0.4, com_m: [0.0, 0.0, 0.0294], inertia_kgm2: [0.0004, 0.0004, 0.0005]}
flange_offset_m: 0.045
# The paper's paddle: a disk welded to link 7, centre 0.25 m out along link-7 z, face normal along
# link-7 -x. Paddle frame: origin at the disk centre, z the face normal, x along link-7 z.
paddle:
  radius_m: 0.175
  thickness_m: 0.01
  mass_kg: 0.1
  origin_xyz_m: [0.0, 0.0, 0.25]
  origin_rpy_rad: [0.0, -1.5707963267948966, 0.0]
# The home pose, written by `juggler posture --config cfg/sim.yaml --write`: paddle face up at
# (0.880, -0.000, 0.348) m, vertical stroke capacity 7.42 m/s^2 (A2 qdd, A4 qdd, A7 qdd), docs/posture.md.
home_q_rad: [0.34940255036321005, 1.5272646184605081, 0.80782795526711904, -0.096922435029605694, 0.76323004410799644, -1.5520660259097911, -1.5472917454441575]
# The intercept posture, from `juggler posture --config cfg/sim.yaml --intercept 0.59,0,0.16`: face
# up with the paddle centre at (0.59, 0, 0.16) m, the near part of the paddle under a ball landing
# 0.46 m toward the base from the axis; reached from home in 0.381 s with every joint at its own
# limits. While the law intercepts a ball falling toward the base, the IK's nullspace leans here
# instead of home (ik.intercept_posture, docs/tuning.md).
intercept_q_rad: [0.67557859882903326, 1.910237360708396, 1.182744657129523, 0.50483779903626314, 0.56024482711568591, -2.0572119441179759, -1.4359390642751058]
