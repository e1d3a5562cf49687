"""Curved shells from MacNeal & Harder's (1985) obstacle course: the Scordelis–Lo roof, the
pinched hemisphere and the pinched cylinder, and what the drilling factor μ does to them."""

import numpy as np
import pytest

from lipscript.fe import ShellModel
from lipscript.fe.meshes import cylindrical_panel, hemisphere_quarter, lumped_surface_load

RADIUS, LENGTH, HALF_ANGLE, THICKNESS = 25.0, 50.0, np.radians(40.0), 0.25
YOUNG, POISSON, GRAVITY = 4.32e8, 0.0, 90.0
REFERENCE = 0.3024  # vertical deflection at the midside of the free edge


def roof_deflection(divisions, drilling=None):
    """Downward deflection at the free edge's midpoint, quarter model with symmetry."""
    vertices, triangles = cylindrical_panel(RADIUS, LENGTH / 2, HALF_ANGLE, divisions, divisions)
    options = {} if drilling is None else {"drilling": drilling}
    model = ShellModel(vertices, triangles, THICKNESS, YOUNG, POISSON, **options)
    x = vertices[:, 0]
    phi = np.arctan2(vertices[:, 1], vertices[:, 2])
    fixed = np.zeros((vertices.shape[0], 6), dtype=bool)
    diaphragm = np.isclose(x, LENGTH / 2)
    fixed[np.ix_(diaphragm, [1, 2, 3])] = True  # rigid in its own (y, z) plane
    midspan = np.isclose(x, 0.0)
    fixed[np.ix_(midspan, [0, 4, 5])] = True  # symmetry about x = 0
    crown = np.isclose(phi, 0.0)
    fixed[np.ix_(crown, [1, 3, 5])] = True  # symmetry about y = 0
    loads = lumped_surface_load(vertices, triangles, [0.0, 0.0, -GRAVITY])
    displacement = model.solve(loads, fixed)
    point = np.flatnonzero(midspan & np.isclose(phi, HALF_ANGLE))
    assert point.size == 1
    return -displacement[point[0], 2]


def test_scordelis_lo_roof_within_one_and_a_half_percent():
    coarse, fine = roof_deflection(24), roof_deflection(48)
    assert coarse < fine < REFERENCE  # monotone convergence from below (stiff CST membrane)
    assert fine == pytest.approx(REFERENCE, rel=0.015)
    # Richardson extrapolation (second order) lands within 1 % of the reference.
    assert fine + (fine - coarse) / 3 == pytest.approx(REFERENCE, rel=0.01)


# The pinched hemisphere: R = 10, t = 0.04, E = 6.825e7, ν = 0.3, an 18° hole at the pole,
# forces of 2 pulling out along ±x and pushing in along ±y on the equator; the radial
# displacement under the loads is 0.094 (MacNeal & Harder's value). Quarter model.
HEMISPHERE = dict(radius=10.0, thickness=0.04, young=6.825e7, poisson=0.3, hole=np.radians(18))
HEMISPHERE_REFERENCE = 0.094


def hemisphere_deflections(divisions, drilling=None):
    """Radial displacement (outward at the +x load, inward at the +y load), N × N quarter."""
    h = HEMISPHERE
    vertices, triangles = hemisphere_quarter(h["radius"], h["hole"], divisions, divisions)
    options = {} if drilling is None else {"drilling": drilling}
    model = ShellModel(vertices, triangles, h["thickness"], h["young"], h["poisson"], **options)
    x, y, z = vertices.T
    fixed = np.zeros((vertices.shape[0], 6), dtype=bool)
    on_xz = y == 0.0
    on_yz = x == 0.0
    fixed[np.ix_(on_xz, [1, 3, 5])] = True  # symmetry about y = 0: v, θx, θz
    fixed[np.ix_(on_yz, [0, 4, 5])] = True  # symmetry about x = 0: u, θy, θz
    (pull,) = np.flatnonzero(on_xz & (z == 0.0))
    (push,) = np.flatnonzero(on_yz & (z == 0.0))
    fixed[pull, 2] = True  # the loads balance; this only stops a rigid drift along z
    loads = np.zeros((vertices.shape[0], 6))
    loads[pull, 0] = 1.0  # half of each force of 2: the load points lie on symmetry planes
    loads[push, 1] = -1.0
    displacement = model.solve(loads, fixed)
    return displacement[pull, 0], -displacement[push, 1]


# The pinched cylinder: R = 300, L = 600, t = 3, E = 3e6, ν = 0.3, rigid diaphragms at both
# ends, two opposite forces P = 1 pinching the midspan; displacement under the load
# 1.8248e-5 (Flügge's series solution, as MacNeal & Harder quote it). Octant model.
CYLINDER = dict(radius=300.0, length=600.0, thickness=3.0, young=3e6, poisson=0.3)
CYLINDER_REFERENCE = 1.8248e-5


def cylinder_deflection(divisions, drilling=None):
    """Inward displacement under the load, N × N octant (x ∈ [0, L/2], φ ∈ [0, π/2])."""
    c = CYLINDER
    vertices, triangles = cylindrical_panel(c["radius"], c["length"] / 2, np.pi / 2,
                                            divisions, divisions)
    options = {} if drilling is None else {"drilling": drilling}
    model = ShellModel(vertices, triangles, c["thickness"], c["young"], c["poisson"], **options)
    x = vertices[:, 0]
    phi = np.arctan2(vertices[:, 1], vertices[:, 2])
    fixed = np.zeros((vertices.shape[0], 6), dtype=bool)
    fixed[np.ix_(np.isclose(x, c["length"] / 2), [1, 2, 3])] = True  # the diaphragm: v, w, θx
    fixed[np.ix_(np.isclose(x, 0.0), [0, 4, 5])] = True  # midspan symmetry: u, θy, θz
    fixed[np.ix_(np.isclose(phi, 0.0), [1, 3, 5])] = True  # symmetry about y = 0: v, θx, θz
    fixed[np.ix_(np.isclose(phi, np.pi / 2), [2, 3, 4])] = True  # about z = 0: w, θx, θy
    (point,) = np.flatnonzero(np.isclose(x, 0.0) & np.isclose(phi, 0.0))
    loads = np.zeros((vertices.shape[0], 6))
    loads[point, 2] = -0.25  # a quarter of P: the point lies on two symmetry planes
    return -model.solve(loads, fixed)[point, 2]


MESHES = (8, 16, 32, 64)


@pytest.fixture(scope="module")
def hemisphere():
    return {n: hemisphere_deflections(n) for n in MESHES}


@pytest.fixture(scope="module")
def cylinder():
    return {n: cylinder_deflection(n) for n in MESHES}


def test_hemisphere_mesh_is_a_quarter_sphere_with_outward_normals():
    vertices, triangles = hemisphere_quarter(10.0, np.radians(18), 6, 5)
    np.testing.assert_allclose(np.linalg.norm(vertices, axis=1), 10.0, rtol=1e-14)
    assert vertices[:, 2].min() == 0.0
    assert vertices[:, 2].max() == pytest.approx(10.0 * np.cos(np.radians(18)))
    assert (vertices[:, :2] >= 0.0).all()
    p = vertices[triangles]
    normals = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    assert (np.einsum("ij,ij->i", normals, p.mean(axis=1)) > 0).all()


def test_pinched_hemisphere_converges_to_within_one_percent(hemisphere):
    pulled = [hemisphere[n][0] for n in MESHES]
    pushed = [hemisphere[n][1] for n in MESHES]
    # The quarter mesh is symmetric about φ = 45°: the two load points move alike.
    np.testing.assert_allclose(pulled, pushed, rtol=1e-9)
    errors = [HEMISPHERE_REFERENCE - d for d in pulled]
    assert all(e > 0 for e in errors)  # from below (stiff coarse facets) ...
    assert errors == sorted(errors, reverse=True)  # ... closer with every refinement
    assert pulled[-1] == pytest.approx(HEMISPHERE_REFERENCE, rel=0.01)  # 64 x 64


def test_pinched_cylinder_converges_to_within_half_a_percent(cylinder):
    deflections = [cylinder[n] for n in MESHES]
    steps = np.diff(deflections)
    assert (steps > 0).all()  # monotone from below ...
    assert (np.abs(steps[1:]) < 0.25 * np.abs(steps[:-1])).all()  # ... converging
    assert deflections[0] < 0.9 * CYLINDER_REFERENCE  # 8 x 8 is far off
    # From 32 x 32 on within 0.5 %; the mesh family's own limit lies about 0.2 % above
    # the reference (docs/fe.md).
    for n in (32, 64):
        assert cylinder[n] == pytest.approx(CYLINDER_REFERENCE, rel=0.005)


def drilling_effect(deflection, divisions):
    """Relative change of a deflection when μ goes from 10⁻³ to 10⁻²."""
    return deflection(divisions, drilling=1e-2) / deflection(divisions, drilling=1e-3) - 1


def test_drilling_factor_hardly_matters_for_the_roof_or_the_cylinder():
    assert abs(drilling_effect(roof_deflection, 16)) < 0.002
    assert abs(drilling_effect(cylinder_deflection, 16)) < 0.002


def test_drilling_factor_stiffens_a_coarse_doubly_curved_shell():
    # A flat facet cannot follow a doubly curved surface's in-plane rotations without
    # drilling strain: on a coarse hemisphere μ stiffens the shell a lot; the effect fades
    # as the facets get smaller (docs/fe.md has the measured table).
    def pulled(divisions, drilling):
        return hemisphere_deflections(divisions, drilling)[0]

    effects = [drilling_effect(pulled, n) for n in (8, 16, 32)]
    assert effects[0] < -0.1  # more than 10 % stiffer at 8 x 8
    assert all(e < 0 for e in effects)
    assert abs(effects[1]) < abs(effects[0]) / 5 and abs(effects[2]) < abs(effects[1]) / 5
