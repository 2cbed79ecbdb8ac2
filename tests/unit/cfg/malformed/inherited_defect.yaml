# The defect is in the base file: the error names that file.
base: parts/negative_radius.yaml
