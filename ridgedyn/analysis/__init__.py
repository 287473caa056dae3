"""Analysis of run signals: the FFT engine (pyfftw), Welch spectra, band powers, Pacinian weighting and the
BioTac-like sensor channel, and the tracing of spectral lines to the texture, the ridges and the modes.
"""
