"""Physics models on top of the FE core: contact and friction laws, damping, surfaces (flat, sine, random,
measured), scan and load protocols, the virtual sensors (base pressure patch, stress probes), the
viscoelastic (Prony series) skin, the fluid-filled core, and the modes of the skin on its core with the
contact held.
"""
