# Composition roots.
