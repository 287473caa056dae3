"""Results: netCDF datasets with provenance, figures written atomically, ParaView export.
"""
