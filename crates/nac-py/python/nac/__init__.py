"""nac: natural adaptive control for robot manipulators, from NumPy.

Python bindings of the ``nac`` Rust workspace (Lee, Wensing and Park, "A
Natural Adaptive Control Law for Robot Manipulators", ICRA 2018).

Conventions (those of the Rust crates):

* per body ``phi = [m, h_x, h_y, h_z, I_xx, I_yy, I_zz, I_xy, I_yz, I_zx]``,
  ``h = m c``, inertia about the body frame's origin; the whole robot's
  ``params = [phi_0; ...; phi_(n-1)]`` (length ``10 n``, base first);
* the pseudo-inertia ``P = f(phi) = [[tr(I)/2 1 - I, h], [h^T, m]]``, positive
  definite exactly when ``phi`` is physically consistent;
* dynamics ``M(q) qdd + C(q, qd) qd + g(q) = tau`` with ``C`` the
  Christoffel-consistent Coriolis matrix (``Mdot - 2 C`` skew-symmetric);
* the affine-invariant metric ``tr(P^-1 X P^-1 Y)`` (twice the paper's eq. 13).

Arrays are C-contiguous ``float64``; inputs that already are such arrays are
read in place. Dynamics are module-level functions in Pinocchio's style, the
model first (``nac.rnea(model, q, qd, qdd)``); the model keeps the work
buffers, so calls on one model must not run concurrently.

Errors: ``ValueError`` for bad input (wrong length or shape, non-finite
values, unknown names, physically inconsistent parameters where consistency
is needed), ``TypeError`` for ``None`` or complex values where an array of
floats is expected, ``OSError`` (``FileNotFoundError``) for files; the
message is the Rust error's.

Example::

    import numpy as np, nac
    wam = nac.Model.from_urdf("assets/robots/wam7.urdf")
    q, qd, qdd = np.zeros(7), np.ones(7), np.zeros(7)
    tau = nac.rnea(wam, q, qd, qdd)
    Y = nac.regressor(wam, q, qd, qdd)
    assert np.allclose(Y @ wam.params, tau)
"""

from ._nac import (
    AdaptiveController,
    Model,
    __version__,
    aba,
    adjoint,
    adjoint_inv,
    bregman_divergence,
    consistency,
    coriolis_matrix,
    crba,
    distance,
    gravity,
    inertial_params,
    is_consistent,
    kinetic_energy,
    metric,
    natural_gradient,
    natural_step,
    nonlinear_effects,
    plant_aba,
    potential_energy,
    pseudo_inertia,
    pullback_metric,
    regressor,
    rnea,
    simulate,
    slotine_li,
    slotine_li_regressor,
    slotine_li_with_adjoint,
    sweep,
)

NATURAL_STEPS = ("euler", "exact-inverse", "retraction")
"""The discrete steps of the natural law accepted by :func:`natural_step`."""

ADAPTATION_LAWS = (
    "no-adaptation",
    "euclidean",
    "const-pullback",
    "natural",
    "natural-exact-inverse",
    "natural-retraction",
)
"""The adaptation laws accepted by :class:`AdaptiveController`."""


def energy(model: Model, q, qd) -> float:
    """Total mechanical energy ``1/2 qd^T M(q) qd + V(q)``."""
    return kinetic_energy(model, q, qd) + potential_energy(model, q)


__all__ = [
    "ADAPTATION_LAWS",
    "AdaptiveController",
    "Model",
    "NATURAL_STEPS",
    "__version__",
    "aba",
    "adjoint",
    "adjoint_inv",
    "bregman_divergence",
    "consistency",
    "coriolis_matrix",
    "crba",
    "distance",
    "energy",
    "gravity",
    "inertial_params",
    "is_consistent",
    "kinetic_energy",
    "metric",
    "natural_gradient",
    "natural_step",
    "nonlinear_effects",
    "plant_aba",
    "potential_energy",
    "pseudo_inertia",
    "pullback_metric",
    "regressor",
    "rnea",
    "simulate",
    "slotine_li",
    "slotine_li_regressor",
    "slotine_li_with_adjoint",
    "sweep",
]
