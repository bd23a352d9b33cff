"""numerics/md/moduli.py: the moduli of a crystal in closed form, a disordered packing against finite strains."""

from __future__ import annotations

import math

import numpy as np
import pytest

from oddgrowth.numerics.md import hessian as md_hessian
from oddgrowth.numerics.md import moduli as md
from oddgrowth.numerics.md import neighbors, packing, relax
from oddgrowth.numerics.md.forces import Disks
from oddgrowth.numerics.md.hertz import KN_PAPER

#: The crystal patch's edge grains miss neighbours (it is cut from an infinite lattice and held by nothing), so
#: two layers are clamped: every free grain then has its six neighbours and is balanced.
CRYSTAL_CLAMP = 2.0


def _crystal_contact(overlap, radius=0.5, kn=KN_PAPER):
    """``(k, f, a)`` of a contact of two equal disks overlapping by ``overlap``: R_eff = radius/2."""
    r_eff = radius / 2.0
    return 1.5 * kn * math.sqrt(r_eff * overlap), kn * math.sqrt(r_eff * overlap) * overlap, 2 * radius - overlap


@pytest.mark.parametrize("overlap", [1e-4, 1e-2, 5e-2])
def test_triangular_crystal_has_the_closed_form_moduli(overlap):
    """B = sqrt3/2 (k + f/a), G = sqrt3/4 (k - 3f/a), P = sqrt3 f/a; the non-affine term vanishes by symmetry
    (every grain a centre of inversion), so the relaxed values equal the Born ones.  The tolerance, 1e-9
    relative, is round-off of sums over ~1500 contacts with a Voronoi area each."""
    pos, radii, r_out = md._crystal(12, overlap)
    res = md.moduli(pos, radii, r_out, clamp_depth=CRYSTAL_CLAMP, sectors=4)
    bulk, shear, pressure = md.triangular_crystal_moduli(*_crystal_contact(overlap))
    assert pytest.approx(bulk, rel=1e-9) == res.B and pytest.approx(shear, rel=1e-9) == res.G
    assert res.pressure == pytest.approx(pressure, rel=1e-9)
    assert res.B_affine == pytest.approx(res.B, rel=1e-9) and res.G_affine == pytest.approx(res.G, rel=1e-9)
    assert res.G_pure_shear == pytest.approx(res.G_simple_shear, rel=1e-9)  # hexagonal symmetry: isotropic
    assert res.nu == pytest.approx((bulk - shear) / (bulk + shear), rel=1e-9)
    assert res.n_rattlers == 0 and res.B_err < 1e-9 * bulk  # every sector is the same crystal


def test_triangular_crystal_by_finite_strain():
    """The independent finite-strain calculation gives the closed form too: strain 1e-5 changes an overlap of
    1e-2 by 1e-5 relative, and the central difference leaves its square, 1e-10; f_tol = 1e-11 against a
    stress change G e d ~ 6e-4 adds < 1e-7.  Tolerance 1e-6 relative."""
    overlap = 1e-2
    pos, radii, r_out = md._crystal(10, overlap)
    res = md.finite_strain_moduli(pos, radii, r_out, clamp_depth=CRYSTAL_CLAMP, sectors=4, strain=1e-5)
    bulk, shear, _ = md.triangular_crystal_moduli(*_crystal_contact(overlap))
    assert pytest.approx(bulk, rel=1e-6) == res.B and pytest.approx(shear, rel=1e-6) == res.G
    assert res.method == "finite-strain"


def test_the_closed_form_is_the_pressure_derivative():
    """B of the closed form is -dP/d(ln A) of the crystal's pressure P(a) = sqrt3 f(a)/a (A ~ a^2): a check of
    the formula by a derivative of an independent expression (central difference, step 1e-7 of the overlap)."""
    def pressure(overlap):
        return md.triangular_crystal_moduli(*_crystal_contact(overlap))[2]

    overlap, h = 1e-2, 1e-7
    # a = 1 - overlap; d ln A = 2 da / a = -2 d(overlap) / a
    a = 1.0 - overlap
    dp_dlnA = (pressure(overlap + h) - pressure(overlap - h)) / (2 * h) * (-a / 2.0)
    assert md.triangular_crystal_moduli(*_crystal_contact(overlap))[0] == pytest.approx(-dp_dlnA, rel=1e-6)


@pytest.fixture(scope="module")
def disordered():
    """A small jammed packing: 150 paper radii compressed to phi = 0.86 (P ~ 2.5) and relaxed to 1e-10."""
    radii = packing.radii_cycle(150)
    positions, rc = packing.place_random(radii, 0.35, np.random.default_rng(3))
    positions, disks = packing.rescale(positions, Disks(radii, rc), 0.86)
    res = relax.run("newton", positions, disks, f_tol=1e-10)
    assert res.converged
    return res.positions, radii, disks.container_radius


def test_disordered_packing_agrees_with_finite_strain(disordered):
    """Born minus non-affine equals finite strains +-1e-5 relaxed to f_tol = 1e-11.

    Tolerance from the strain: the central difference leaves the relative error (e d/delta)^2 ~ (1e-5 x 1.1 /
    1e-2)^2 ~ 1e-6 (delta the typical overlap; measured 1.3e-6 for G at this size, 2e-8 at e = 1e-6, the e^2
    law); f_tol/(G e d) ~ 6e-8 for the relaxation; 2e-5 allows a factor ~10."""
    pos, radii, rc = disordered
    lin = md.moduli(pos, radii, rc, sectors=4, annuli=2)
    fin = md.finite_strain_moduli(pos, radii, rc, sectors=4, annuli=2, strain=1e-5)
    for name in ("B", "G", "G_pure_shear", "G_simple_shear"):
        assert getattr(fin, name) == pytest.approx(getattr(lin, name), rel=2e-5), name
    # (the affine values differ by the rattlers' contacts, which the finite strains keep: 1e-4 relative here)
    assert fin.B_affine == pytest.approx(lin.B_affine, rel=1e-3)
    assert fin.sectors["G"] == pytest.approx(lin.sectors["G"], rel=1e-4)  # sub-regions as well
    assert 0.5 * lin.G_affine > lin.G  # the non-affine relaxation matters in a disordered packing
    assert lin.solve_residual < 1e-6 and lin.negative_modes >= 0 and fin.negative_modes == -1


@pytest.mark.parametrize("min_contacts", [md.MIN_CONTACTS, 3])
def test_rattlers_are_removed_until_every_free_grain_has_enough_contacts(disordered, min_contacts):
    pos, radii, rc = disordered
    res = md.moduli(pos, radii, rc, sectors=4, annuli=2, min_contacts=min_contacts)
    net = md.contact_network(pos, radii)
    rho = np.hypot(pos[:, 0], pos[:, 1])
    clamped = (rho > res.clamp_radius) | (rho + radii > rc)
    kept = md.remove_rattlers(radii.size, net, clamped, min_contacts)
    live = kept[net.i] & kept[net.j]
    z = np.bincount(net.i[live], minlength=radii.size) + np.bincount(net.j[live], minlength=radii.size)
    assert res.n_rattlers == int((~kept).sum())
    assert np.all(z[kept & ~clamped] >= min_contacts)
    assert res.n_free + res.n_clamped + res.n_rattlers == res.n_grains
    if min_contacts == 3:  # this packing has grains with two contacts: the d + 1 rule removes them
        assert res.n_rattlers > md.moduli(pos, radii, rc, sectors=4, annuli=2).n_rattlers


def test_the_interior_hessian_is_the_md_hessian(disordered):
    """The assembled blocks are those of numerics/md/hessian.py, restricted to the free grains."""
    pos, radii, rc = disordered
    net = md.contact_network(pos, radii)
    free = np.hypot(pos[:, 0], pos[:, 1]) < rc - 2.0
    index = np.full(radii.size, -1)
    index[free] = np.arange(int(free.sum()))
    mine = md._hessian_free(radii.size, net, index).toarray()
    disks = Disks(radii, rc)
    full = md_hessian.hessian(pos, disks, neighbors.build(pos, radii)).toarray()
    dof = np.concatenate((np.flatnonzero(free), np.flatnonzero(free) + radii.size))
    np.testing.assert_allclose(mine, full[np.ix_(dof, dof)], rtol=1e-12, atol=1e-9)


def test_a_rotated_packing_has_the_same_moduli(disordered):
    """Rotating by 45 degrees swaps the pure and the simple shear and leaves B and G (their mean) unchanged."""
    pos, radii, rc = disordered
    c = s = math.sqrt(0.5)
    rotated = pos @ np.array([[c, -s], [s, c]]).T
    a = md.moduli(pos, radii, rc, sectors=4, annuli=2)
    b = md.moduli(rotated, radii, rc, sectors=4, annuli=2)
    assert pytest.approx(a.B, rel=1e-9) == b.B and pytest.approx(a.G, rel=1e-9) == b.G
    assert b.G_pure_shear == pytest.approx(a.G_simple_shear, rel=1e-9)


def test_a_packing_without_rigidity_is_flagged():
    """A crystal whose grains no longer touch (spread by 2 %, as a packing unjammed by growth): the moduli are
    zero, and the result says that these are not a solid's moduli; a jammed one says nothing."""
    pos, radii, r_out = md._crystal(10, 1e-2)
    jammed = md.moduli(pos, radii, r_out, clamp_depth=CRYSTAL_CLAMP, sectors=4)
    loose = md.moduli(1.02 * pos, radii, 1.02 * r_out, clamp_depth=CRYSTAL_CLAMP, sectors=4)
    assert jammed.warnings == ()
    assert loose.B == 0.0 and loose.G == 0.0 and len(loose.warnings) == 1
    assert "the packing is not rigid" in loose.warnings[0]
    assert md.moduli_warnings(100.0, 10.0, 115.0, 1e-3)[0].startswith("the non-affine solve has a relative residual")
    assert md.moduli_warnings(100.0, 10.0, 115.0, 1e-9, 2) == ()  # harmless negative modes are not flagged
    assert "2 negative eigenvalues: the relaxed state is a saddle" in md.moduli_warnings(1.0, -1.0, 11.0, 1e-9, 2)[1]


def test_the_inertia_counts_negative_modes():
    """The pivots' signs of the symmetric factorisation give the number of negative eigenvalues (Sylvester's law
    of inertia), checked on a small symmetric tridiagonal matrix against its eigenvalues."""
    from scipy import sparse
    from scipy.sparse.linalg import splu

    diag = np.array([3.0, -1.0, 2.0, -0.5, 4.0])
    a = sparse.diags(diag) + sparse.diags([0.1] * 4, 1) + sparse.diags([0.1] * 4, -1)
    lu = splu(a.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True})
    assert md._negative_modes(lu) == int(np.count_nonzero(np.linalg.eigvalsh(a.toarray()) < 0)) == 2


@pytest.mark.parametrize("kwargs, match", [
    ({"sectors": 1}, r"sectors=1 must be an integer in \[2, 64\]"),
    ({"annuli": 0}, r"annuli=0 must be an integer in \[1, 64\]"),
    ({"clamp_depth": 2.0, "exclude_depth": 1.0}, r"exclude_depth=1.0 must be >= clamp_depth=2.0"),
    ({"kn": -1.0}, r"Kn=-1.0 must be > 0"),
    ({"exclude_depth": 100.0}, r"leaves no interior to measure"),
    ({"min_contacts": 7}, r"min_contacts=7 must be an integer in \[0, 6\]"),
])
def test_bad_arguments_are_named(disordered, kwargs, match):
    pos, radii, rc = disordered
    with pytest.raises(ValueError, match=match):
        md.moduli(pos, radii, rc, **kwargs)


def test_bad_packings_are_named():
    with pytest.raises(ValueError, match=r"positions has shape \(3,\); it must be \[n, 2\]"):
        md.moduli(np.zeros(3), np.ones(3), 5.0)
    with pytest.raises(ValueError, match=r"radii has shape \(2,\); it must be \[n\] = \[3\]"):
        md.moduli(np.zeros((3, 2)), np.ones(2), 5.0)
    with pytest.raises(ValueError, match=r"r_out=0.0 must be > 0"):
        md.moduli(np.zeros((3, 2)), np.ones(3), 0.0)
    with pytest.raises(ValueError, match=r"strain=0.0 must be > 0"):
        md.finite_strain_moduli(*md._crystal(8, 1e-2), clamp_depth=CRYSTAL_CLAMP, strain=0.0)


def test_the_cli_help_defaults_are_the_librarys():
    from oddgrowth.cli.moduli import HELP_DEFAULTS

    assert HELP_DEFAULTS == {"sectors": md.DEFAULT_SECTORS, "annuli": md.DEFAULT_ANNULI,
                             "clamp_depth": md.CLAMP_DEPTH, "exclude_depth": md.EXCLUDE_DEPTH,
                             "min_contacts": md.MIN_CONTACTS}
