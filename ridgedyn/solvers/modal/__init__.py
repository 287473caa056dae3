"""Reduced-order (modal + contact) dynamic solver: ``dynamic.solver = "modal"``.

Modules: :mod:`.basis` (modes, residual flexibility, on-disk cache), :mod:`.stepping`
(exact step of damped oscillators), :mod:`.contact` (frictional contact on the contact DOFs),
:mod:`.jacobian` (its active-set Jacobian's rows), :mod:`.woodbury` (the carried inverse's updates),
:mod:`.fluid` (the fluid layer as a load of the system),
:mod:`.slots` (the same solve on the touching candidates only),
:mod:`.system` (the JAX system, state and step), :mod:`.sampler` (its outputs),
:mod:`.setup` (building it from a Config).
"""
