"""Explicit central-difference dynamics with exact kinematic contact: the integrator, its drivers, the set-up that
builds it from a configuration, and selective mass scaling.
"""
