"""The package version (single source; read by pyproject through setuptools' dynamic version)."""
__version__ = "0.1.0"
