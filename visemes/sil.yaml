# The rest pose: the `_` token, and the pose a script starts from. No constraints, so the
# solve is the zero field and the face is exactly its undeformed mesh.
name: sil
phonemes: []
description: rest, lips together, jaw closed (the undeformed face)
source: chosen (the face's rest pose is the neutral face)
mirror: true
method: min-energy
stages: {}
