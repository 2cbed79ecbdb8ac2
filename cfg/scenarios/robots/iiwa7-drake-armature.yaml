# cfg/robots/iiwa7.yaml with Drake's iiwa 7 reflected rotor inertias as its armature: N^2 I_r from
# RobotLocomotion/models iiwa_description/sdf/iiwa7_no_collision.sdf (drake:gear_ratio 160,
# drake:rotor_inertia): 1.836 4.447 3.242 1.817 1.392 1.402 1.392 kg m^2, against the shipped 0.5 0.5
# 0.3 0.3 0.3 0.1 0.1. For the juggle's sensitivity to the armature (docs/armature.md,
# cfg/campaigns/unknown-ball-drake-armature.yaml). Everything else as iiwa7.yaml, home pose included.
name: iiwa7-drake-armature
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
    armature_kgm2: 1.836
    link: {mass_kg: 2.7025, com_m: [0.0, -0.0347, 0.113], inertia_kgm2: [0.0171, 0.0163, 0.006]}
  - name: A2
    origin_xyz_m: [0.0, 0.0, 0.183]
    origin_rpy_rad: [1.5707963267948966, 0.0, -3.141592653589793]
    axis: [0, 0, 1]
    position_limit_deg: 120
    velocity_limit_deg_s: 98
    acceleration_limit_rad_s2: 5.44
    torque_limit_Nm: 176
    armature_kgm2: 4.447
    link: {mass_kg: 2.7258, com_m: [0.0, 0.0668, 0.0344], inertia_kgm2: [0.017, 0.0162, 0.0061]}
  - name: A3
    origin_xyz_m: [0.0, 0.184, 0.0]
    origin_rpy_rad: [1.5707963267948966, 0.0, 3.141592653589793]
    axis: [0, 0, 1]
    position_limit_deg: 170
    velocity_limit_deg_s: 100
    acceleration_limit_rad_s2: 5.69
    torque_limit_Nm: 110
    armature_kgm2: 3.242
    link: {mass_kg: 3.175, com_m: [0.0, 0.0296, 0.1265], inertia_kgm2: [0.025, 0.0238, 0.0076]}
  - name: A4
    origin_xyz_m: [0.0, 0.0, 0.2155]
    origin_rpy_rad: [1.5707963267948966, 0.0, 0.0]
    axis: [0, 0, 1]
    position_limit_deg: 120
    velocity_limit_deg_s: 130
    acceleration_limit_rad_s2: 11.01
    torque_limit_Nm: 110
    armature_kgm2: 1.817
    link: {mass_kg: 2.73, com_m: [0.0, 0.067, 0.034], inertia_kgm2: [0.017, 0.0162, 0.0061]}
  - name: A5
    origin_xyz_m: [0.0, 0.184, 0.0]
    origin_rpy_rad: [1.5707963267948966, 0.0, -3.141592653589793]
    axis: [0, 0, 1]
    position_limit_deg: 170
    velocity_limit_deg_s: 140
    acceleration_limit_rad_s2: 11.78
    torque_limit_Nm: 110
    armature_kgm2: 1.392
    link: {mass_kg: 1.69, com_m: [0.0001, 0.021, 0.076], inertia_kgm2: [0.01, 0.0087, 0.00449]}
  - name: A6
    origin_xyz_m: [0.0, 0.0, 0.2155]
    origin_rpy_rad: [1.5707963267948966, 0.0, 0.0]
    axis: [0, 0, 1]
    position_limit_deg: 120
    velocity_limit_deg_s: 180
    acceleration_limit_rad_s2: 13.76
    torque_limit_Nm: 40
    armature_kgm2: 1.402
    link: {mass_kg: 1.8, com_m: [0.0, 0.0026, 0.0005], inertia_kgm2: [0.0051, 0.0049, 0.0035]}
  - name: A7
    origin_xyz_m: [0.0, 0.0805, 0.0]
    origin_rpy_rad: [1.5707963267948966, 0.0, 3.141592653589793]
    axis: [0, 0, 1]
    position_limit_deg: 175
    velocity_limit_deg_s: 180
    acceleration_limit_rad_s2: 13.17
    torque_limit_Nm: 40
    armature_kgm2: 1.392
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
# The intercept posture, as cfg/robots/iiwa7.yaml's (the kinematics and limits are the same; the
# armature does not enter the posture tool's timing).
intercept_q_rad: [0.67557859882903326, 1.910237360708396, 1.182744657129523, 0.50483779903626314, 0.56024482711568591, -2.0572119441179759, -1.4359390642751058]
