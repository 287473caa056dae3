"""Physics models on top of the FE core: contact and friction laws, damping, surfaces (flat, sine, random,
measured), scan and load protocols, the virtual sensors (base pressure patch, stress probes), the
viscoelastic (Prony series) skin and the fluid-filled core.
"""
