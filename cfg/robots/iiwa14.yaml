# KUKA LBR iiwa 14 R820.
# Joint origins, inertias and acceleration limits from Drake's public model iiwa14_no_collision.urdf;
# every joint turns about its child link's z axis. Position, velocity and torque limits are KUKA's
# published values.
# armature_kgm2: reflected rotor inertia at each joint (gear ratio^2 x motor rotor inertia). KUKA
# publishes no rotor inertias: these are estimates, an order of magnitude, from a ~1:160 harmonic
# drive and rotor inertias of 0.4-3e-5 kg m^2 typical of frameless servo motors of the joint's
# torque class (docs/armature.md). The plant adds them to each joint's own inertia.
name: iiwa14
base:
  mass_kg: 5.0
  com_m: [-0.1, 0.0, 0.07]
  inertia_kgm2: [0.05, 0.06, 0.03]
joints:
  - name: A1
    origin_xyz_m: [0.0, 0.0, 0.1575]
    origin_rpy_rad: [0.0, 0.0, 0.0]
    axis: [0, 0, 1]
    position_limit_deg: 170
    velocity_limit_deg_s: 85
    acceleration_limit_rad_s2: 8.57
    torque_limit_Nm: 320
    armature_kgm2: 0.8
    link: {mass_kg: 5.76, com_m: [0.0, -0.03, 0.12], inertia_kgm2: [0.033, 0.0333, 0.0123]}
  - name: A2
    origin_xyz_m: [0.0, 0.0, 0.2025]
    origin_rpy_rad: [1.5707963267948966, 0.0, 3.141592653589793]
    axis: [0, 0, 1]
    position_limit_deg: 120
    velocity_limit_deg_s: 85
    acceleration_limit_rad_s2: 8.57
    torque_limit_Nm: 320
    armature_kgm2: 0.8
    link: {mass_kg: 6.35, com_m: [0.0003, 0.059, 0.042], inertia_kgm2: [0.0305, 0.0304, 0.011]}
  - name: A3
    origin_xyz_m: [0.0, 0.2045, 0.0]
    origin_rpy_rad: [1.5707963267948966, 0.0, 3.141592653589793]
    axis: [0, 0, 1]
    position_limit_deg: 170
    velocity_limit_deg_s: 100
    acceleration_limit_rad_s2: 8.74
    torque_limit_Nm: 176
    armature_kgm2: 0.5
    link: {mass_kg: 3.5, com_m: [0.0, 0.03, 0.13], inertia_kgm2: [0.025, 0.0238, 0.0076]}
  - name: A4
    origin_xyz_m: [0.0, 0.0, 0.2155]
    origin_rpy_rad: [1.5707963267948966, 0.0, 0.0]
    axis: [0, 0, 1]
    position_limit_deg: 120
    velocity_limit_deg_s: 75
    acceleration_limit_rad_s2: 11.36
    torque_limit_Nm: 176
    armature_kgm2: 0.5
    link: {mass_kg: 3.5, com_m: [0.0, 0.067, 0.034], inertia_kgm2: [0.017, 0.0164, 0.006]}
  - name: A5
    origin_xyz_m: [0.0, 0.1845, 0.0]
    origin_rpy_rad: [-1.5707963267948966, 3.141592653589793, 0.0]
    axis: [0, 0, 1]
    position_limit_deg: 170
    velocity_limit_deg_s: 130
    acceleration_limit_rad_s2: 12.23
    torque_limit_Nm: 110
    armature_kgm2: 0.3
    link: {mass_kg: 3.5, com_m: [0.0001, 0.021, 0.076], inertia_kgm2: [0.01, 0.0087, 0.00449]}
  - name: A6
    origin_xyz_m: [0.0, 0.0, 0.2155]
    origin_rpy_rad: [1.5707963267948966, 0.0, 0.0]
    axis: [0, 0, 1]
    position_limit_deg: 120
    velocity_limit_deg_s: 135
    acceleration_limit_rad_s2: 15.72
    torque_limit_Nm: 40
    armature_kgm2: 0.1
    link: {mass_kg: 1.8, com_m: [0.0, 0.0006, 0.0004], inertia_kgm2: [0.0049, 0.0047, 0.0036]}
  - name: A7
    origin_xyz_m: [0.0, 0.081, 0.0]
    origin_rpy_rad: [-1.5707963267948966, 3.141592653589793, 0.0]
    axis: [0, 0, 1]
    position_limit_deg: 175
    velocity_limit_deg_s: 135
    acceleration_limit_rad_s2: 15.72
    torque_limit_Nm: 40
    armature_kgm2: 0.1
    link: {mass_kg: 1.2, com_m: [0.0, 0.0, 0.02], inertia_kgm2: [0.001, 0.001, 0.001]}
flange_offset_m: 0.045
paddle:
  radius_m: 0.175
  thickness_m: 0.01
  mass_kg: 0.1
  origin_xyz_m: [0.0, 0.0, 0.25]
  origin_rpy_rad: [0.0, -1.5707963267948966, 0.0]
home_q_rad: [0.0, 1.0471975511965976, 0.0, -1.5707963267948966, 0.0, -1.0471975511965976, 0.0]
