"""The flat thin-shell triangle: CST membrane + DKT plate + drilling term, 18 x 18.

Each triangle is stiffened in its own local frame (the thesis's §3.1): vertex 1 at the
origin, vertex 2 on the +x axis, vertex 3 in the upper half plane, so the vertices are
(0, 0, 0), (a, 0, 0), (b, c, 0) with a > 0, c > 0. The local matrix is rotated to global
coordinates with ``K = Tᵀ k T``, T the block-diagonal 18 x 18 rotation.

DOFs per node are (u, v, w, θx, θy, θz): translations along x, y, z and rotations about
x, y, z (right-handed). In the plate's local frame the Kirchhoff rotations are
θx = ∂w/∂y and θy = −∂w/∂x.

- Membrane: constant strain triangle, plane stress.
- Bending: the Discrete Kirchhoff Triangle of Batoz, Bathe & Ho (1980), integrated exactly
  by the 3-point mid-side rule (the integrand BᵀDB is quadratic).
- Drilling: Cook, Malkus & Plesha (1989, p. 352), ``E t A μ [[1,-½,-½],[-½,1,-½],[-½,-½,1]]``
  on θz. It sees only differences of θz, so rigid rotations stay force-free.

Everything is batched over triangles: arrays carry a leading axis of length m.
"""

from __future__ import annotations

import numpy as np

#: Default drilling factor μ of the Cook–Malkus–Plesha term. Small enough not to stiffen the
#: shell (tests show the results of interest move < 0.5 % over μ ∈ [1e-3, 1e-2]), large
#: enough to keep the reduced stiffness well conditioned on nearly flat parts of a mesh.
DEFAULT_DRILLING = 3e-3

#: The 3-point rule at the mid-side points, exact for quadratics on a triangle; weights are
#: fractions of the area.
_MIDSIDE_POINTS = np.array([[0.5, 0.0], [0.5, 0.5], [0.0, 0.5]])
_MIDSIDE_WEIGHTS = np.full(3, 1.0 / 3.0)

_DRILLING_PATTERN = np.array([[1.0, -0.5, -0.5], [-0.5, 1.0, -0.5], [-0.5, -0.5, 1.0]])


def local_frames(xyz: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Local frames of triangles.

    Parameters
    ----------
    xyz : (m, 3, 3) float
        Vertex positions, ``xyz[e, i]`` is vertex i of triangle e.

    Returns
    -------
    rotation : (m, 3, 3) float
        Rows are the local axes (e1, e2, n) in global coordinates: ``local = rotation @ global``.
    planar : (m, 3, 2) float
        Local (x, y) of the three vertices: (0, 0), (a, 0), (b, c).
    area : (m,) float
        Triangle areas (zero for a degenerate triangle).
    """
    edge12 = xyz[:, 1] - xyz[:, 0]
    edge13 = xyz[:, 2] - xyz[:, 0]
    normal = np.cross(edge12, edge13)
    twice_area = np.linalg.norm(normal, axis=1)
    length12 = np.linalg.norm(edge12, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        e1 = edge12 / length12[:, None]
        e3 = normal / twice_area[:, None]
    e2 = np.cross(e3, e1)
    rotation = np.stack([e1, e2, e3], axis=1)
    planar = np.zeros((xyz.shape[0], 3, 2))
    planar[:, 1, 0] = length12
    planar[:, 2, 0] = np.einsum("ij,ij->i", edge13, e1)
    planar[:, 2, 1] = np.einsum("ij,ij->i", edge13, e2)
    return rotation, planar, 0.5 * twice_area


def _plane_stress(young: np.ndarray, poisson: float) -> np.ndarray:
    """(m, 3, 3) plane-stress constitutive matrices for Young's moduli (m,)."""
    base = np.array([[1.0, poisson, 0.0], [poisson, 1.0, 0.0], [0.0, 0.0, 0.5 * (1.0 - poisson)]])
    return (young / (1.0 - poisson**2))[:, None, None] * base


def membrane_stiffness(planar, area, young, poisson, thickness) -> np.ndarray:
    """CST membrane stiffness, (m, 6, 6) over local DOFs (u1, v1, u2, v2, u3, v3)."""
    x, y = planar[..., 0], planar[..., 1]
    b = np.stack([y[:, 1] - y[:, 2], y[:, 2] - y[:, 0], y[:, 0] - y[:, 1]], axis=1)
    c = np.stack([x[:, 2] - x[:, 1], x[:, 0] - x[:, 2], x[:, 1] - x[:, 0]], axis=1)
    strain = np.zeros((planar.shape[0], 3, 6))
    strain[:, 0, 0::2] = b
    strain[:, 1, 1::2] = c
    strain[:, 2, 0::2] = c
    strain[:, 2, 1::2] = b
    strain /= (2.0 * area)[:, None, None]
    material = _plane_stress(young, poisson)
    return (thickness * area)[:, None, None] * _congruence(strain, material)


def _congruence(b: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Batched Bᵀ D B for b (m, r, s), d (m, r, r)."""
    return np.swapaxes(b, 1, 2) @ (d @ b)


def _quadratic_shape_gradients(xi: float, eta: float) -> np.ndarray:
    """(2, 6) d/dξ, d/dη of the 6-node quadratic shape functions at (ξ, η).

    N1..N3 at the vertices, N4 on side 23, N5 on side 31, N6 on side 12 (Batoz et al.).
    """
    zeta = 1.0 - xi - eta
    d_xi = [
        -4.0 * zeta + 1.0,
        4.0 * xi - 1.0,
        0.0,
        4.0 * eta,
        -4.0 * eta,
        4.0 * (zeta - xi),
    ]
    d_eta = [
        -4.0 * zeta + 1.0,
        0.0,
        4.0 * eta - 1.0,
        4.0 * xi,
        4.0 * (zeta - eta),
        -4.0 * xi,
    ]
    return np.array([d_xi, d_eta])


def dkt_rotation_coefficients(planar: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """DKT normal rotations βx, βy as combinations of the quadratic shape functions.

    βx = Σₖ Cx[:, k] Nₖ · U and βy = Σₖ Cy[:, k] Nₖ · U with U = (w1, θx1, θy1, w2, ...).
    Kirchhoff: βx = −∂w/∂x = θy, βy = −∂w/∂y = −θx (Batoz, Bathe & Ho 1980, appendix).

    Parameters
    ----------
    planar : (m, 3, 2) local vertex coordinates.

    Returns
    -------
    cx, cy : (m, 9, 6) coefficients (DOF, shape function).
    """
    x, y = planar[..., 0], planar[..., 1]
    # Sides k = 4, 5, 6 join vertices (i, j) = (2, 3), (3, 1), (1, 2).
    i_side = np.array([1, 2, 0])
    j_side = np.array([2, 0, 1])
    xij = x[:, i_side] - x[:, j_side]
    yij = y[:, i_side] - y[:, j_side]
    lsq = xij**2 + yij**2
    a = -xij / lsq
    b = 0.75 * xij * yij / lsq
    c = (0.25 * xij**2 - 0.5 * yij**2) / lsq
    d = -yij / lsq
    e = (0.25 * yij**2 - 0.5 * xij**2) / lsq
    m = planar.shape[0]
    cx = np.zeros((m, 9, 6))
    cy = np.zeros((m, 9, 6))
    # Vertex n (0-based) touches the sides "before" (kb) and "after" (ka) it in the formulas:
    # node 1: sides 6 and 5, node 2: sides 4 and 6, node 3: sides 5 and 4 (0-based 2/1, 0/2, 1/0).
    for node, (k_plus, k_minus) in enumerate(((2, 1), (0, 2), (1, 0))):
        w, tx, ty = 3 * node, 3 * node + 1, 3 * node + 2
        col_p, col_m = 3 + k_plus, 3 + k_minus
        cx[:, w, col_p] = 1.5 * a[:, k_plus]
        cx[:, w, col_m] = -1.5 * a[:, k_minus]
        cx[:, tx, col_p] = b[:, k_plus]
        cx[:, tx, col_m] = b[:, k_minus]
        cx[:, ty, node] = 1.0
        cx[:, ty, col_p] = -c[:, k_plus]
        cx[:, ty, col_m] = -c[:, k_minus]
        cy[:, w, col_p] = 1.5 * d[:, k_plus]
        cy[:, w, col_m] = -1.5 * d[:, k_minus]
        cy[:, tx, node] = -1.0
        cy[:, tx, col_p] = e[:, k_plus]
        cy[:, tx, col_m] = e[:, k_minus]
        cy[:, ty, col_p] = -b[:, k_plus]
        cy[:, ty, col_m] = -b[:, k_minus]
    return cx, cy


def dkt_curvature_matrix(planar: np.ndarray, xi: float, eta: float) -> np.ndarray:
    """(m, 3, 9) DKT curvature matrix B at (ξ, η): κ = (βx,x, βy,y, βx,y + βy,x) = B U."""
    cx, cy = dkt_rotation_coefficients(planar)
    grad_ref = _quadratic_shape_gradients(xi, eta)  # (2, 6)
    x, y = planar[..., 0], planar[..., 1]
    # Jacobian of x = x1 + x21 ξ + x31 η; its inverse maps reference to physical gradients.
    jac = np.stack(
        [
            np.stack([x[:, 1] - x[:, 0], y[:, 1] - y[:, 0]], axis=1),
            np.stack([x[:, 2] - x[:, 0], y[:, 2] - y[:, 0]], axis=1),
        ],
        axis=1,
    )
    grad = np.linalg.solve(jac, np.broadcast_to(grad_ref, (planar.shape[0], 2, 6)))
    bx = np.einsum("mik,mdk->mdi", cx, grad)  # (m, 2, 9): d βx / d(x, y)
    by = np.einsum("mik,mdk->mdi", cy, grad)
    return np.stack([bx[:, 0], by[:, 1], bx[:, 1] + by[:, 0]], axis=1)


def bending_stiffness(planar, area, young, poisson, thickness) -> np.ndarray:
    """DKT plate stiffness, (m, 9, 9) over local DOFs (w1, θx1, θy1, w2, ...)."""
    rigidity = _plane_stress(young, poisson) * (thickness**3 / 12.0)[:, None, None]
    stiffness = np.zeros((planar.shape[0], 9, 9))
    for (xi, eta), weight in zip(_MIDSIDE_POINTS, _MIDSIDE_WEIGHTS):
        curvature = dkt_curvature_matrix(planar, xi, eta)
        stiffness += _congruence(curvature, rigidity) * weight
    return stiffness * area[:, None, None]


def drilling_stiffness(area, young, thickness, drilling) -> np.ndarray:
    """Cook–Malkus–Plesha drilling stiffness, (m, 3, 3) over (θz1, θz2, θz3)."""
    return (young * thickness * area * drilling)[:, None, None] * _DRILLING_PATTERN


def local_stiffness_batch(planar, area, young, poisson, thickness, drilling) -> np.ndarray:
    """(m, 18, 18) element stiffness in the local frame, DOFs (u, v, w, θx, θy, θz) per node."""
    m = planar.shape[0]
    local = np.zeros((m, 3, 6, 3, 6))
    membrane = membrane_stiffness(planar, area, young, poisson, thickness).reshape(m, 3, 2, 3, 2)
    bending = bending_stiffness(planar, area, young, poisson, thickness).reshape(m, 3, 3, 3, 3)
    local[:, :, 0:2, :, 0:2] = membrane
    local[:, :, 2:5, :, 2:5] = bending
    local[:, :, 5, :, 5] = drilling_stiffness(area, young, thickness, drilling)
    return local.reshape(m, 18, 18)


def element_stiffness_batch(
    xyz, young, poisson: float, thickness, drilling: float = DEFAULT_DRILLING
) -> np.ndarray:
    """Global-frame stiffness of many shell triangles at once.

    Parameters
    ----------
    xyz : (m, 3, 3) float
        Vertex positions (length unit L).
    young : float or (m,) float
        Young's modulus per triangle (force / L²).
    poisson : float
        Poisson's ratio.
    thickness : float or (m,) float
        Shell thickness (L).
    drilling : float
        Drilling factor μ of the Cook–Malkus–Plesha term.

    Returns
    -------
    (m, 18, 18) float
        Symmetric stiffness; row/column ``6 i + d`` is node i's DOF d of (u, v, w, θx, θy, θz).
        Degenerate (zero-area) triangles give non-finite entries; callers validate meshes.
    """
    xyz = np.asarray(xyz, dtype=float)
    m = xyz.shape[0]
    young = np.broadcast_to(np.asarray(young, dtype=float), (m,))
    thickness = np.broadcast_to(np.asarray(thickness, dtype=float), (m,))
    rotation, planar, area = local_frames(xyz)
    local = local_stiffness_batch(planar, area, young, float(poisson), thickness, drilling)
    # Translations and rotations transform alike (both are vectors under proper rotations),
    # so T is six copies of the 3 x 3 frame rotation.
    glob = np.einsum(
        "mpi,mapbq,mqj->maibj", rotation, local.reshape(m, 6, 3, 6, 3), rotation, optimize=True
    ).reshape(m, 18, 18)
    return 0.5 * (glob + np.swapaxes(glob, 1, 2))


def element_stiffness(
    xyz, young: float, poisson: float, thickness: float, drilling: float = DEFAULT_DRILLING
) -> np.ndarray:
    """(18, 18) global-frame stiffness of one shell triangle with vertices ``xyz`` (3, 3)."""
    xyz = np.asarray(xyz, dtype=float).reshape(1, 3, 3)
    return element_stiffness_batch(xyz, young, poisson, thickness, drilling)[0]
