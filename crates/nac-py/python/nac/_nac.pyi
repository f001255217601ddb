"""Type stubs of the compiled module ``nac._nac`` (re-exported by ``nac``).

Shapes use ``n`` for the number of joints. Every array argument is read as
``float64`` (C-contiguous arrays in place, anything else converted); every
array returned is a new C-contiguous ``float64`` array.
"""

from os import PathLike
from typing import Any, Optional, Sequence, TypedDict, Union, final, type_check_only

import numpy as np
import numpy.typing as npt
from numpy.typing import ArrayLike

# Names that exist only in these stubs are private or `type_check_only`, so
# that `python -m mypy.stubtest nac._nac` checks everything else against the
# compiled module.
_Vector = npt.NDArray[np.float64]
_Matrix = npt.NDArray[np.float64]
_StrPath = Union[str, PathLike[str]]

__all__ = [
    "Model",
    "AdaptiveController",
    "rnea",
    "gravity",
    "nonlinear_effects",
    "crba",
    "aba",
    "plant_aba",
    "coriolis_matrix",
    "regressor",
    "slotine_li",
    "slotine_li_regressor",
    "slotine_li_with_adjoint",
    "kinetic_energy",
    "potential_energy",
    "pseudo_inertia",
    "inertial_params",
    "adjoint",
    "adjoint_inv",
    "is_consistent",
    "consistency",
    "bregman_divergence",
    "metric",
    "distance",
    "pullback_metric",
    "natural_gradient",
    "natural_step",
    "simulate",
    "sweep",
    "__version__",
]

__version__: str

@final
class Model:
    """A rigid-body tree of ``n`` one-degree-of-freedom joints, its inertial
    parameters and the work buffers of the algorithms.

    ``params = [phi_0; ...; phi_(n-1)]``, per body
    ``phi = [m, h_x, h_y, h_z, I_xx, I_yy, I_zz, I_xy, I_yz, I_zx]`` with
    ``h = m c`` and ``I`` about the body frame's origin (paper eq. 10).
    """

    @staticmethod
    def from_urdf(path: _StrPath, check_consistency: bool = True) -> Model:
        """Loads a URDF file. Fixed joints are merged (their links become
        frames). ``OSError`` if unreadable, ``ValueError`` if malformed or,
        with ``check_consistency``, if a link's pseudo-inertia is not
        positive-definite."""
    @staticmethod
    def from_urdf_string(text: str, check_consistency: bool = True) -> Model:
        """Loads URDF text (``<string>`` in error messages)."""
    def copy(self) -> Model:
        """An independent copy with its own buffers."""
    def __copy__(self) -> Model: ...
    def __deepcopy__(self, memo: Any) -> Model: ...
    @property
    def name(self) -> str:
        """The URDF robot name."""
    @property
    def nv(self) -> int:
        """The number of joints ``n``."""
    @property
    def n_params(self) -> int:
        """``10 n``."""
    @property
    def joint_names(self) -> list[str]:
        """Joint names, base to tip; body ``i`` moves with joint ``i``."""
    @property
    def body_names(self) -> list[str]:
        """The moving links' names, in joint order."""
    @property
    def parents(self) -> list[Optional[int]]:
        """Each body's parent body (``None``: the base)."""
    @property
    def frames(self) -> list[str]:
        """Fixed frames (merged links, tool plates); body names are frames too."""
    @property
    def params(self) -> _Vector:
        """``Phi``, shape ``(10 n,)`` (a copy). Settable (finite values, no
        consistency check)."""
    @params.setter
    def params(self, value: ArrayLike) -> None: ...
    def link_params(self, i: int) -> _Vector:
        """``phi_i``, shape ``(10,)``."""
    def set_link_params(self, i: int, phi: ArrayLike) -> None:
        """Sets ``phi_i``."""
    @property
    def joint_params(self) -> _Matrix:
        """Shape ``(n, 3)``, rows ``[Ia, Fv, Fc]`` (armature, viscous and
        Coulomb friction). Settable (finite, non-negative)."""
    @joint_params.setter
    def joint_params(self, value: ArrayLike) -> None: ...
    @property
    def gravity(self) -> _Vector:
        """Gravity in the base frame, default ``[0, 0, -9.81]``. Settable."""
    @gravity.setter
    def gravity(self, value: ArrayLike) -> None: ...
    def consistency_margins(self) -> _Vector:
        """Per body ``lambda_min / max|lambda|`` of ``f(phi_i)``, shape ``(n,)``."""
    def frame_pose(self, q: ArrayLike, frame: str) -> _Matrix:
        """The 4x4 homogeneous pose ``[[R, p], [0, 1]]`` of ``frame`` in the base."""
    def frame_jacobian(self, q: ArrayLike, frame: str, local: bool = False) -> _Matrix:
        """The ``6 x n`` Jacobian ``[omega; v]`` of ``frame``: base coordinates
        (joint screws) or, with ``local``, the frame's own."""

def rnea(model: Model, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> _Vector:
    """Inverse dynamics ``tau = M(q) qdd + C(q, qd) qd + g(q)`` (RNEA), ``(n,)``."""

def gravity(model: Model, q: ArrayLike) -> _Vector:
    """``g(q) = rnea(q, 0, 0)``, ``(n,)``."""

def nonlinear_effects(model: Model, q: ArrayLike, qd: ArrayLike) -> _Vector:
    """``C(q, qd) qd + g(q) = rnea(q, qd, 0)``, ``(n,)``."""

def crba(model: Model, q: ArrayLike) -> _Matrix:
    """The mass matrix ``M(q)`` (CRBA), full and symmetric, ``(n, n)``,
    armature on the diagonal."""

def aba(model: Model, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> _Vector:
    """Forward dynamics ``qdd = M(q)^-1 (tau - C(q, qd) qd - g(q))`` (ABA), ``(n,)``."""

def plant_aba(model: Model, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> _Vector:
    """Forward dynamics as the simulated plant computes it (the lean batched
    kernel on one lane, which ``simulate`` steps with), ``(n,)``: within
    rounding of ``aba``. ``tau`` is the net torque (the plant subtracts its
    friction law first), so a loop built on it reproduces ``simulate``
    exactly for a truth model without joint friction."""

def coriolis_matrix(model: Model, q: ArrayLike, qd: ArrayLike) -> _Matrix:
    """The Christoffel-consistent ``C(q, qd)``, ``(n, n)``: ``Mdot - 2 C`` is
    skew-symmetric."""

def regressor(model: Model, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> _Matrix:
    """``Y(q, qd, qdd)``, ``(n, 10 n)``, with ``Y @ params == rnea(q, qd, qdd)``
    (paper eq. 4; armature excluded)."""

def slotine_li(model: Model, q: ArrayLike, qd: ArrayLike, v: ArrayLike, a: ArrayLike) -> _Vector:
    """``M(q) a + C(q, qd) v + g(q)``, ``(n,)``."""

def slotine_li_regressor(model: Model, q: ArrayLike, qd: ArrayLike, v: ArrayLike, a: ArrayLike) -> _Matrix:
    """``Y(q, qd, a, v)``, ``(n, 10 n)``, with
    ``Y @ params == M(q) a + C(q, qd) v + g(q)`` (paper eq. 7)."""

def slotine_li_with_adjoint(
    model: Model, q: ArrayLike, qd: ArrayLike, v: ArrayLike, a: ArrayLike, r: ArrayLike
) -> tuple[_Vector, _Vector]:
    """``(M a + C v + g, b)`` with ``b = Y(q, qd, a, v)^T r`` (``(10 n,)``, the
    signal of every adaptation law, eq. 23), in O(n) without forming ``Y``."""

def kinetic_energy(model: Model, q: ArrayLike, qd: ArrayLike) -> float:
    """``1/2 qd^T M(q) qd``."""

def potential_energy(model: Model, q: ArrayLike) -> float:
    """``-g . sum_i m_i c_i``."""

def pseudo_inertia(phi: ArrayLike) -> _Matrix:
    """``P = f(phi) = [[tr(I)/2 1 - I, h], [h^T, m]]``, ``(4, 4)`` (eq. 10-12)."""

def inertial_params(p: ArrayLike) -> _Vector:
    """``phi = f^-1(P)``, ``(10,)``, of the symmetric 4x4 pseudo-inertia
    ``P`` given as ``p``; ``I = tr(Sigma) 1 - Sigma``."""

def adjoint(b: ArrayLike) -> _Matrix:
    """``B = f*(b)``: the symmetric 4x4 with ``tr(f(x) B) = x . b`` for all ``x``."""

def adjoint_inv(b: ArrayLike) -> _Vector:
    """The inverse of the adjoint: for the symmetric 4x4 ``B`` given as ``b``,
    the ``(10,)`` vector with ``adjoint(result) == B``."""

def is_consistent(phi: ArrayLike) -> bool:
    """Whether ``f(phi)`` is positive-definite (physically consistent)."""

def consistency(phi: ArrayLike) -> tuple[float, float, float]:
    """``(lambda_min, lambda_max, lambda_min / max|lambda|)`` of ``f(phi)``."""

def bregman_divergence(p: ArrayLike, q: ArrayLike) -> float:
    """``D(P || Q) = log(det Q / det P) + tr(Q^-1 P) - 4`` (eq. 18-20). Each
    argument a ``(4, 4)`` pseudo-inertia or ``(10,)`` parameters."""

def metric(p: ArrayLike, x: ArrayLike, y: ArrayLike) -> float:
    """``g_P(X, Y) = tr(P^-1 X P^-1 Y)`` (twice the paper's eq. 13)."""

def distance(p1: ArrayLike, p2: ArrayLike) -> float:
    """``d(P1, P2) = (sum_i log^2 lambda_i(P1^-1 P2))^(1/2)`` (eq. 14)."""

def pullback_metric(phi: ArrayLike) -> _Matrix:
    """``G(phi)``, ``(10, 10)``: the pullback of ``g`` through ``f``."""

def natural_gradient(p: ArrayLike, b: ArrayLike) -> _Matrix:
    """``P B P``: the natural law is ``dP/dt = -(1/gamma) P B P`` (eq. 27)."""

def natural_step(p: ArrayLike, b: ArrayLike, h: float, step: str = "euler") -> _Matrix:
    """One step of ``dP/dt = -(1/gamma) P B P`` with ``h = dt / gamma``:
    ``"euler"`` ``P - h P B P`` (may leave the cone), ``"exact-inverse"``
    ``(P^-1 + h B)^-1`` (``ValueError`` once that is not positive-definite),
    ``"retraction"`` ``P^1/2 expm(-h P^1/2 B P^1/2) P^1/2`` (always
    positive-definite)."""

@final
class AdaptiveController:
    """Slotine-Li control with Remark 1's gains, ``u = Y(q, qd, a - lambda r, v) Phi_hat``
    with ``qt = q - q_d``, ``v = qd_d - lambda qt``, ``a = qdd_d - lambda (qd - qd_d)``,
    ``r = qd - v``, and an adaptation law driven by ``b = Y^T r``; reference
    ``q_d,i(t) = A_i (cos(2 pi t / T_i) - 1)``."""

    def __new__(
        cls,
        estimate: Model,
        law: str = "natural",
        gain: Optional[float] = None,
        *,
        lambda_: float = 10.0,
        links: Optional[Sequence[int]] = None,
        control_rate: float = 1000.0,
        amplitude: Optional[ArrayLike] = None,
        period: Optional[ArrayLike] = None,
        rounds: int = 1,
    ) -> AdaptiveController:
        """``law`` one of ``nac.ADAPTATION_LAWS``; ``gain = 1/gamma`` (default:
        the paper's, 5e-5 Euclidean, 1 otherwise); ``links`` the adapted
        bodies (default all); amplitude (rad, default 0.8) and period (s,
        default 5) per joint or for all."""
    def tick(self, q: ArrayLike, qd: ArrayLike, t: float) -> _Vector:
        """Torque at time ``t`` for the measured state, then one adaptation step."""
    def tick_towards(
        self, q: ArrayLike, qd: ArrayLike, q_d: ArrayLike, qd_d: ArrayLike, qdd_d: ArrayLike
    ) -> _Vector:
        """As ``tick`` towards the caller's own desired state."""
    def desired(self, t: float) -> tuple[_Vector, _Vector, _Vector]:
        """``(q_d, qd_d, qdd_d)`` of the reference at ``t``."""
    @property
    def estimate(self) -> _Vector:
        """``Phi_hat``, ``(10 n,)``."""
    def estimate_model(self) -> Model:
        """A copy of the estimated model."""
    @property
    def consistent(self) -> list[bool]:
        """Per adapted link: is ``f(phi_hat)`` positive-definite?"""
    @property
    def all_consistent(self) -> bool: ...
    def consistency_margins(self) -> _Vector:
        """Per adapted link ``lambda_min / max|lambda|`` of ``f(phi_hat)``."""
    def divergence_to(self, truth: Model) -> float:
        """``sum_i D(f(phi_i) || f(phi_hat_i))`` over the adapted links (eq. 25).

        Raises ``ValueError`` if ``truth`` has another number of joints than
        the estimate."""
    def param_error_norm(self, truth: Model) -> float:
        """``|Phi_hat - Phi|`` over the adapted links.

        Raises ``ValueError`` if ``truth`` has another number of joints than
        the estimate."""
    @property
    def torque(self) -> _Vector:
        """The torque of the last tick (zeros before the first)."""
    @property
    def b(self) -> _Vector:
        """``b = Y^T r`` of the last tick, ``(13 n,)`` (links, then joints;
        zeros before the first tick)."""
    @property
    def r(self) -> _Vector:
        """``r = qd - v`` of the last tick (zeros before the first)."""
    @property
    def tracking_error(self) -> _Vector:
        """``q - q_d`` of the last tick (zeros before the first)."""
    @property
    def law(self) -> str: ...
    @property
    def gain(self) -> float: ...
    @property
    def links(self) -> list[int]: ...
    @property
    def dt(self) -> float: ...
    @property
    def duration(self) -> float: ...

@type_check_only
class RoundResult(TypedDict):
    round: int
    amplitude: float
    rms_deg: float

@type_check_only
class SimResult(TypedDict):
    rms_deg: float
    rms_last_round_deg: float
    frac_inconsistent: float
    max_torque: float
    final_divergence: float
    final_param_error: float
    ticks: int
    saturated_frac: float
    rounds: list[RoundResult]
    diverged: bool
    diverged_at: Optional[float]
    reason: Optional[str]
    record: Optional[dict[str, _Vector]]
    wall_seconds: float

def simulate(
    truth: Model,
    controller: AdaptiveController,
    *,
    plant_rate: float = 10000.0,
    integrator: str = "semi-implicit-euler",
    max_tracking_error: float = 6.283185307179586,
    record_every: Optional[int] = None,
) -> SimResult:
    """One closed-loop trial on the Rust simulator (plant ``truth`` by ABA at
    ``plant_rate``, controller at its control rate, torque held), with the
    study's metrics. ``integrator`` is ``"semi-implicit-euler"`` or
    ``"rk4"``. Advances ``controller``. Releases the GIL, and ``truth`` (the
    plant is a copy), so other threads may use that model meanwhile.
    Raises ``ValueError`` if ``truth`` has another number of joints than the
    controller's estimate."""

@type_check_only
class SweepReport(TypedDict):
    dir: str
    total: int
    skipped: int
    ran: int
    wall_seconds: float

def sweep(
    experiment: _StrPath,
    out_dir: _StrPath,
    *,
    threads: int = 0,
    batch: Optional[int] = None,
    root: Optional[_StrPath] = None,
) -> SweepReport:
    """Runs an experiment TOML file into ``out_dir/<name>/`` as
    ``cargo xtask sweep`` does (files independent of ``threads``); resumes.
    Releases the GIL."""
