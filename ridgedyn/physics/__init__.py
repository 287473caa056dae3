"""Physics models on top of the FE core: contact and friction laws, damping, surfaces (flat, sine, random,
measured), scan and load protocols, and the virtual sensors (base pressure patch, stress probes).
"""
