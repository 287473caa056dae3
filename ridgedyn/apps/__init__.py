"""Applications built on the library: parameter sweeps (local, Dask), figures, the thesis reproduction,
and the output writers shared by the commands and the main job.
"""
