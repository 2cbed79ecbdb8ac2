# A file that is its own base.
base: base_cycle.yaml
