# A base file that does not exist.
base: ../../../../cfg/nope.yaml
