"""The vocabulary of scene schemas, shared by :mod:`rvelab.scene` and the FE² sections (:mod:`rvelab.fe2.scene`).

A schema maps section -> key -> ``(type or tuple of types, default)``; a key
whose default is :data:`REQUIRED` must be given.
"""

#: the default of a key that a scene must give
REQUIRED = object()
