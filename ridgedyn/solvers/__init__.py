"""Time integrators of the dynamic problem: explicit central difference and the reduced-order modal solver."""
