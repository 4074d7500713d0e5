"""A test body: the built-in trout with a thin lateral fin on each side (METHODS §2.7).

The trout's rings (:func:`undulate.body.trout.trout_mesh`) pushed out sideways near
``θ = 0`` and ``θ = π`` over ``ξ ∈ [xi_a, xi_b]``: the ring vertex at angle ``θ`` moves
to ``y = (b + R(ξ) p(θ)) cos θ``, ``R(ξ) = reach · sin(π (ξ − xi_a)/(xi_b − xi_a))``,
``p = max(0, 1 − (φ/φ_w)²)`` with ``φ`` the angle from the side, so each fin is a sheet
a few ring vertices thick (``2 h sin φ``) sticking out to ``b + reach``: a pectoral fin
where the trout's backbone bends with a radius ``1/κ`` of about 0.12 m.
"""

import numpy as np

from undulate.body.body import Body
from undulate.body.trout import trout_half_width, trout_mesh


def finned_trout(*, reach: float = 0.12, xi_a: float = 0.26, xi_b: float = 0.40,
                 n_axial: int = 60, n_around: int = 160, phi_w: float = 0.2) -> Body:
    """The 0.40 m trout with two lateral fins reaching ``reach`` (m) beyond its side.

    Parameters
    ----------
    reach : float
        Largest reach of a fin beyond the body's half-width (m).
    xi_a, xi_b : float
        Fin root along the body, fractions of L from the nose.
    n_axial, n_around : int
        Rings and vertices per ring of the trout mesh.
    phi_w : float
        Half-angle of the ring arc pushed out (rad): the fin's thickness.

    Returns
    -------
    Body
        A fish with the trout's landmarks (nose, tail, fix point 0.083 m).
    """
    L = 0.40
    V, F = trout_mesh(length=L, n_axial=n_axial, n_around=n_around)
    ring = V[1:-1].reshape(n_axial, n_around, 3)
    xi = ring[:, 0, 0] / L
    theta = 2.0 * np.pi * np.arange(n_around) / n_around
    q = np.clip((xi - xi_a) / (xi_b - xi_a), 0.0, 1.0)
    R = reach * np.sin(np.pi * q)
    phi = np.minimum(np.abs(np.angle(np.exp(1j * theta))),
                     np.abs(np.angle(np.exp(1j * (theta - np.pi)))))
    p = np.clip(1.0 - (phi / phi_w) ** 2, 0.0, None)
    b = trout_half_width(xi) * L
    ring[:, :, 1] = (b[:, None] + R[:, None] * p[None, :]) * np.cos(theta)[None, :]
    V[1:-1] = ring.reshape(-1, 3)
    landmarks = {"nose": np.zeros(3), "tail": np.array([L, 0.0, 0.0]),
                 "fix_point": np.array([0.083, 0.0, 0.0])}
    return Body(kind="fish", V=V, F=F, landmarks=landmarks, name="finned trout")
