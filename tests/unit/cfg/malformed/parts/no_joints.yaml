# Helper of broken_model_file.yaml: a model file without joints.
name: no_joints
base: {mass_kg: 1.0, com_m: [0, 0, 0], inertia_kgm2: [0.1, 0.1, 0.1]}
joints: []
