"""Sign conventions of the force and pressure outputs, shared by the quasi-static and dynamic solvers.

The surface lies above the skin (its force on the skin points along -y where they touch).
Every output variable these apply to carries its text as the ``sign_convention`` attribute.
"""

#: Normal forces (quasi-static ``tip_fn``; dynamic ``normal_force``, ``contact_fn``).
NORMAL_SIGN_CONVENTION = ("compression positive: a normal force is the magnitude of the compressive force between the "
                          "surface and the skin, > 0 while they press on each other (the surface lies above the skin, "
                          "so its force on the skin points along -y)")
#: Tangential forces (quasi-static ``tip_ft``; dynamic ``friction_force``, ``contact_ft``).
TANGENTIAL_SIGN_CONVENTION = "x-component of the force of the surface on the skin (+x: along the section's x axis)"
#: Pressures and base tractions (dynamic ``pressure``, ``base_sensor_pressure``).
PRESSURE_SIGN_CONVENTION = "compression positive: normal traction on the fixed base, > 0 when the skin presses on it"
