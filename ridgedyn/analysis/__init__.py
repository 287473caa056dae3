"""Analysis of run signals: the FFT engine (pyfftw), Welch spectra, band powers, Pacinian weighting and the
BioTac-like sensor channel.
"""
