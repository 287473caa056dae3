"""Sub-commands of the ``ridgedyn`` CLI (one module each, see :mod:`ridgedyn.cli`)."""
