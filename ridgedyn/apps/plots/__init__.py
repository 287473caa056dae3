"""Figures. Every figure is built from results (models, datasets), never by re-running a solver."""
