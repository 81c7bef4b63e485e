/* test_ms_amg.c - mechsim through the elasticity AMG (linear_solver = amg, common/saamg.h):
 * oedometers against the closed form, Mohr-Coulomb against the direct solver, the choice of
 * `auto`, and an out-of-memory factorisation reported as such (not as a collapse). */
#include "tests/mechsim/test_ms_util.h"
#include "mechsim/ms_internal.h"
#include "mechsim/io.h"
#include "common/fault.h"
#include "common/sparse.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const double K_PA = 375e6, G_PA = 343e6;

/* 3D oedometer, nx x ny x nz zones (z graded), top load p by traction or a rigid platen. */
static ms_model *oedometer_3d(int nx, int ny, int nz, const char *solver, const char *top, double p,
                              const char *material_extra)
{
    char scene[4096];
    snprintf(scene, sizeof scene,
             "[mesh]\nnx = %d\nny = %d\nnz = %d\nlength_x_m = 3\nlength_y_m = 2.5\nlength_z_m = 8\ngrowth_z = 1.15\n"
             "[mechanics]\nlinear_solver = %s\nratio_target = %s\n"
             "[mech_material S]\nmodel = %s\nbulk_modulus_pa = %g\nshear_modulus_pa = %g\n%s"
             "[mech_boundary L]\nface = xmin\ntype = roller\n[mech_boundary R]\nface = xmax\ntype = roller\n"
             "[mech_boundary F]\nface = ymin\ntype = roller\n[mech_boundary K]\nface = ymax\ntype = roller\n"
             "[mech_boundary B]\nface = zmin\ntype = roller\n"
             "[mech_boundary T]\nface = zmax\ntype = %s\npressure_pa = %g\n",
             nx, ny, nz, solver, material_extra[0] ? "1e-7" : "1e-9", material_extra[0] ? "mohr-coulomb" : "elastic", K_PA, G_PA, material_extra, top, p);
    return ms_test_model(scene);
}

/* max over nodes of |u - u_exact| / |u_z(top)|, u_exact = (0, 0, -p z / M) */
static double oedometer_error(const ms_model *m, double p)
{
    const cm_mesh *me = ms_model_mesh(m);
    const double *u = ms_model_displacement(m), *x = cm_mesh_nodes(me);
    double M = K_PA + 4.0 / 3.0 * G_PA, zmax = 0.0, err = 0.0;
    int nn = cm_mesh_n_nodes(me);
    for (int q = 0; q < nn; q++) zmax = fmax(zmax, x[3 * q + 2]);
    double top = p * zmax / M;
    for (int q = 0; q < nn; q++) {
        double e = fmax(fmax(fabs(u[3 * q]), fabs(u[3 * q + 1])), fabs(u[3 * q + 2] + p * x[3 * q + 2] / M));
        err = fmax(err, e / top);
    }
    return err;
}

/* The oedometer of nx x ny x nz zones through the AMG on a traction top (every top node its
 * own dofs) and on a rigid platen (one shared dof: the AMG's pseudo-node), against the
 * closed form within 1e-6 of the settlement. */
static void oedometer_3d_both_tops(int nx, int ny, int nz)
{
    const char *tops[2] = {"traction", "platen"};
    for (int t = 0; t < 2; t++) {
        ms_model *m = oedometer_3d(nx, ny, nz, "amg", tops[t], 1e6, "");
        CHECK_INT(m->linear_solver, CM_LS_SAAMG);
        ms_solve_info si;
        CHECK_MSG(ms_model_solve(m, 0, 0, &si) == CM_OK, "%s", cm_error_msg());
        double err = oedometer_error(m, 1e6);
        t_info("%s top: %d Newton iterations, ratio %.2g, max error / settlement %.2g", tops[t], si.newton, si.ratio, err);
        CHECK(err < 1e-6);
        ms_model_free(m);
    }
}

/* the CG tolerance (1e-10 relative residual) times the conditioning of 500 zones bounds
 * the error well below 1e-6 */
TEST(ms_amg_oedometer_3d_closed_form) { oedometer_3d_both_tops(7, 6, 9); }

/* 13 x 12 x 13 = 2028 hexahedra: past solve.c's SLOT_CAP_BYTES, the assembly finds each
 * zone's matrix entries by merging as it goes (no element slots), on a traction top and on
 * a platen's shared dof (a column with every top node's rows). The closed form holds for
 * any zone shape; the tolerance is the 500-zone test's (the 1e-10 CG tolerance times the
 * conditioning: 6e-11 measured at 20^3 on the platen). */
TEST(ms_amg_oedometer_3d_merged_assembly_closed_form) { oedometer_3d_both_tops(13, 12, 13); }

/* Thin, flat zones (100 x 100 m in plan over 8 m: 16.7 x 16.7 x 0.67 m, aspect 25, as the
 * 2 m layers under 50 m cells of cases/field-3d-coarse.ini): the AMG's line smoother
 * (common/saamg.h) on a traction top and on a rigid platen's shared dof. The closed form
 * u_z = -p z / M holds for any zone shape (the trilinear field represents it exactly). The
 * tolerance: the CG tolerance 1e-10 times the conditioning, which grows as the aspect
 * squared (625 x) over the cubes' test above: 1e-6 still bounds it. */
TEST(ms_amg_oedometer_3d_thin_zones_closed_form)
{
    const char *tops[2] = {"traction", "platen"};
    for (int t = 0; t < 2; t++) {
        char scene[4096];
        snprintf(scene, sizeof scene,
                 "[mesh]\nnx = 6\nny = 6\nnz = 12\nlength_x_m = 100\nlength_y_m = 100\nlength_z_m = 8\n"
                 "[mechanics]\nlinear_solver = amg\nratio_target = 1e-9\n"
                 "[mech_material S]\nmodel = elastic\nbulk_modulus_pa = %g\nshear_modulus_pa = %g\n"
                 "[mech_boundary L]\nface = xmin\ntype = roller\n[mech_boundary R]\nface = xmax\ntype = roller\n"
                 "[mech_boundary F]\nface = ymin\ntype = roller\n[mech_boundary K]\nface = ymax\ntype = roller\n"
                 "[mech_boundary B]\nface = zmin\ntype = roller\n"
                 "[mech_boundary T]\nface = zmax\ntype = %s\npressure_pa = 1e6\n", K_PA, G_PA, tops[t]);
        ms_model *m = ms_test_model(scene);
        CHECK_INT(m->linear_solver, CM_LS_SAAMG);
        ms_solve_info si;
        CHECK_MSG(ms_model_solve(m, 0, 0, &si) == CM_OK, "%s", cm_error_msg());
        double err = oedometer_error(m, 1e6);
        t_info("thin zones, %s top: %d Newton iterations, ratio %.2g, max error / settlement %.2g", tops[t], si.newton,
               si.ratio, err);
        CHECK(err < 1e-6);
        ms_model_free(m);
    }
}

TEST(ms_amg_auto_picks_direct_for_2d_and_small_3d)
{
    ms_model *m = oedometer_3d(10, 10, 10, "auto", "traction", 1e6, "");   /* 3 x 11^3 = 3993 */
    CHECK_INT(m->linear_solver, CM_LS_UMFPACK);
    ms_model_free(m);
    m = ms_test_model("[mesh]\nnx = 200\nnz = 200\n[mech_material S]\nmodel = elastic\nbulk_modulus_pa = 1e8\n"
                      "shear_modulus_pa = 1e8\n[mech_boundary B]\nface = zmin\ntype = fixed\n");
    CHECK_INT(m->linear_solver, CM_LS_UMFPACK);   /* 2D: 80802 unknowns, still direct */
    ms_model_free(m);
    /* 3D above the switch (3 x 12^3 = 5184 nodal dofs) */
    m = oedometer_3d(11, 11, 11, "auto", "traction", 1e6, "");
    CHECK_INT(m->linear_solver, CM_LS_SAAMG);
    ms_model_free(m);
}

TEST(ms_amg_plane_and_rz_oedometers_closed_form)
{
    /* 2D modes (2 translations + 1 rotation) and axisymmetric ones (2 translations) */
    const char *mesh[2] = {"[mesh]\nnx = 12\nnz = 30\nlength_x_m = 4\nlength_z_m = 20\ngrowth_z = 1.05\n",
                           "[mesh]\ngeometry = rz\norigin_x_m = 0.5\nnx = 12\nnz = 30\nlength_x_m = 4\nlength_z_m = 20\n"
                           "growth_x = 1.1\n"};
    for (int g = 0; g < 2; g++) {
        char scene[4096];
        snprintf(scene, sizeof scene,
                 "%s[mechanics]\nlinear_solver = amg\nratio_target = 1e-9\n"
                 "[mech_material S]\nmodel = elastic\nbulk_modulus_pa = %g\nshear_modulus_pa = %g\n"
                 "[mech_boundary L]\nface = xmin\ntype = roller\n[mech_boundary R]\nface = xmax\ntype = roller\n"
                 "[mech_boundary B]\nface = zmin\ntype = roller\n"
                 "[mech_boundary T]\nface = zmax\ntype = traction\npressure_pa = 1e6\n", mesh[g], K_PA, G_PA);
        ms_model *m = ms_test_model(scene);
        CHECK_MSG(ms_model_solve(m, 0, 0, NULL) == CM_OK, "%s", cm_error_msg());
        const cm_mesh *me = ms_model_mesh(m);
        const double *u = ms_model_displacement(m), *x = cm_mesh_nodes(me);
        double M = K_PA + 4.0 / 3.0 * G_PA, top = 1e6 * 20 / M, err = 0;
        for (int q = 0; q < cm_mesh_n_nodes(me); q++)
            err = fmax(err, fmax(fabs(u[2 * q]), fabs(u[2 * q + 1] + 1e6 * x[3 * q + 2] / M)) / top);
        t_info("%s: max error / settlement %.2g", g ? "r-z" : "plane strain", err);
        CHECK(err < 1e-6);
        ms_model_free(m);
    }
}

TEST(ms_amg_mohr_coulomb_matches_direct)
{
    /* non-associated (psi = 0 < phi = 30 deg): the tangent is non-symmetric, GMRES; the
     * yielded state, displacements equal to the direct path's within the Newton tolerance
     * (ratio 1e-7); sigma_xx != sigma_yy keeps the stress off the triaxial edge, where the
     * lateral plastic flow is not unique */
    const char *mc = "cohesion_pa = 1e5\nfriction_deg = 30\ndilation_deg = 0\n"
                     "[mech_initial]\nstress = uniform\nstress_xx_pa = -0.5e6\nstress_yy_pa = -0.8e6\nstress_zz_pa = -1e6\n";
    ms_model *a = oedometer_3d(8, 6, 10, "direct", "traction", 3e6, mc);
    ms_model *b = oedometer_3d(8, 6, 10, "amg", "traction", 3e6, mc);
    CHECK_INT(a->linear_solver, CM_LS_UMFPACK);
    CHECK_INT(b->linear_solver, CM_LS_SAAMG);
    ms_solve_info sa, sb;
    CHECK_MSG(ms_model_solve(a, 0, 0, &sa) == CM_OK, "%s", cm_error_msg());
    CHECK_MSG(ms_model_solve(b, 0, 0, &sb) == CM_OK, "%s", cm_error_msg());
    int nd = 3 * cm_mesh_n_nodes(ms_model_mesh(a));
    const double *ua = ms_model_displacement(a), *ub = ms_model_displacement(b);
    double umax = 0, dmax = 0;
    for (int d = 0; d < nd; d++) { umax = fmax(umax, fabs(ua[d])); dmax = fmax(dmax, fabs(ua[d] - ub[d])); }
    t_info("direct: %d Newton, %d plastic zones; amg: %d Newton, %d plastic; max |u_a - u_d| / max |u| = %.2g",
           sa.newton, sa.n_plastic, sb.newton, sb.n_plastic, dmax / umax);
    CHECK(sa.n_plastic == ms_model_n_zones(a));   /* sigma_1 = 3 MPa > N_phi sigma_3 + 2 c sqrt(N_phi) */
    CHECK_INT(sb.n_plastic, sa.n_plastic);
    CHECK(dmax < 1e-6 * umax);
    ms_model_free(a);
    ms_model_free(b);
}

TEST(ms_amg_out_of_memory_is_not_collapse)
{
    /* a factorisation that runs out of memory (fault site umfpack_numeric: UMFPACK's status
     * -1) fails the solve with CM_ERR_NOMEM (exit 1) and says so */
    ms_model *m = oedometer_3d(2, 2, 3, "direct", "traction", 1e6, "");
    cm_fault *ft = cm_fault_create();          /* the test's fault table (common/fault.h) */
    cm_fault_arm(ft, "umfpack_numeric", 1);
    ms_model_set_fault(m, ft);
    int rc = ms_model_solve(m, 0, 0, NULL);
    ms_model_set_fault(m, NULL);
    cm_fault_free(ft);
    const char *msg = cm_error_msg();
    t_info("%s", msg);
    CHECK_INT(rc, CM_ERR_NOMEM);
    CHECK_HAS(msg, "out of memory");
    CHECK_HAS(msg, "try linear_solver = amg");
    CHECK(!t_contains(msg, "collapse") && !t_contains(msg, "singular"));
    /* the model is intact: the next solve succeeds */
    CHECK_MSG(ms_model_solve(m, 0, 0, NULL) == CM_OK, "%s", cm_error_msg());
    CHECK(oedometer_error(m, 1e6) < 1e-9);
    ms_model_free(m);
    /* the program: exit 1 with that message */
    char path[1024], out[8192];
    snprintf(path, sizeof path, "%s/scene.ini", t_tmpdir());
    int ec = t_run(out, sizeof out, "HBSIM_FAULT=umfpack_numeric:1 %s/mechsim run %s --out %s/run", t_bin(), path,
                   t_tmpdir());
    t_info("exit %d: %s", ec, out);
    CHECK_INT(ec, 1);
    CHECK_HAS(out, "out of memory");
    CHECK(!t_contains(out, "collapse"));
}

TEST(ms_amg_mohr_coulomb_substeps_match_direct)
{
    /* every zone yielding over 3 load sub-steps: the plastic tangents are solved by GMRES to
     * 1e-4 (inexact Newton, solve.c MS_ETA_PLASTIC) with the elastic tangent's hierarchy kept
     * (common/sparse.c's reuse rule); the converged state must not depend on the linear
     * solver: displacements equal to the direct path's within the Newton tolerance (ratio
     * 1e-7, as ms_amg_mohr_coulomb_matches_direct) */
    const char *mc = "cohesion_pa = 1e5\nfriction_deg = 30\ndilation_deg = 0\n"
                     "[mech_initial]\nstress = uniform\nstress_xx_pa = -0.5e6\nstress_yy_pa = -0.8e6\nstress_zz_pa = -1e6\n";
    ms_model *a = oedometer_3d(7, 7, 9, "direct", "traction", 3.5e6, mc);
    ms_model *b = oedometer_3d(7, 7, 9, "amg", "traction", 3.5e6, mc);
    a->substeps = b->substeps = 3;
    ms_solve_info sa, sb;
    CHECK_MSG(ms_model_solve(a, 0, 0, &sa) == CM_OK, "%s", cm_error_msg());
    CHECK_MSG(ms_model_solve(b, 0, 0, &sb) == CM_OK, "%s", cm_error_msg());
    int nd = 3 * cm_mesh_n_nodes(ms_model_mesh(a));
    const double *ua = ms_model_displacement(a), *ub = ms_model_displacement(b);
    double umax = 0, dmax = 0;
    for (int d = 0; d < nd; d++) { umax = fmax(umax, fabs(ua[d])); dmax = fmax(dmax, fabs(ua[d] - ub[d])); }
    t_info("direct: %d Newton, %d sub-steps, %d plastic zones; amg: %d Newton, %d sub-steps, %d plastic; "
           "max |u_a - u_d| / max |u| = %.2g", sa.newton, sa.substeps, sa.n_plastic, sb.newton, sb.substeps, sb.n_plastic,
           dmax / umax);
    CHECK_INT(sa.n_plastic, ms_model_n_zones(a));
    CHECK_INT(sb.n_plastic, sa.n_plastic);
    CHECK(sb.substeps >= 3);
    CHECK(dmax < 1e-6 * umax);
    ms_model_free(a);
    ms_model_free(b);
}
