/* test_ms_general_mesh.c - mechsim on general meshes (common/mesh.h): a hand-written gmsh
 * MSH 4.1 mesh of the oedometer with distorted hexahedra and two prisms, and a corner-point
 * grid with dipping layers on irregular pillars. Exact references: the patch test (a linear
 * displacement field is reproduced to round-off by trilinear elements of any shape, the
 * isoparametric map interpolating x exactly) and the oedometer's closed form
 * u_z = -p (z - z_min) / (K + 4G/3) at every node, u_x = u_y = 0. */
#include "tests/testlib.h"
#include "tests/mechsim/test_ms_util.h"
#include "mechsim/model.h"
#include "mechsim/sav.h"
#include "exchange/sav.h"
#include "common/mesh.h"
#include "common/status.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { GX = 2, GY = 2, GZ = 3 };

static int gnode(int i, int j, int k) { return 1 + i + (GX + 1) * (j + (GY + 1) * k); }

/* The box [0, 2] x [0, 1.5] x [0, 3] m, its nodes moved inside their sides' planes (a node on
 * x = 0 keeps x = 0, ...) so that the sides stay plane and every zone is distorted; cell
 * column (0, 0) split into prisms along its diagonal faces (an extruded triangle column: the
 * prisms meet each other by their flat triangles and the hexahedra by bilinear quads, so the
 * mesh is conforming). */
static void write_msh(const char *path, int split)
{
    static char buf[65536];
    size_t o = 0;
#define PUT(...) (o += (size_t)snprintf(buf + o, sizeof buf - o, __VA_ARGS__))
    PUT("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$PhysicalNames\n3\n2 2 \"TOP\"\n2 3 \"BASE\"\n3 1 \"SAND\"\n$EndPhysicalNames\n");
    PUT("$Entities\n0 0 2 1\n1 0 0 3 2 1.5 3 1 2 0\n2 0 0 0 2 1.5 0 1 3 0\n1 0 0 0 2 1.5 3 1 1 2 1 2\n$EndEntities\n");
    int nn = (GX + 1) * (GY + 1) * (GZ + 1);
    PUT("$Nodes\n1 %d 1 %d\n3 1 0 %d\n", nn, nn, nn);
    for (int t = 1; t <= nn; t++) PUT("%d\n", t);
    for (int k = 0; k <= GZ; k++)
        for (int j = 0; j <= GY; j++)
            for (int i = 0; i <= GX; i++) {
                double x = i * 1.0, y = j * 0.75, z = k * 1.0;
                /* distortion: a smooth field, zero across the sides it would leave */
                if (i > 0 && i < GX) x += 0.23 * sin(1.3 * j + 2.1 * k + 0.4);
                if (j > 0 && j < GY) y += 0.17 * cos(0.7 * i + 1.9 * k);
                if (k > 0 && k < GZ) z += 0.21 * sin(2.3 * i + 1.1 * j + 0.3);
                PUT("%.17g %.17g %.17g\n", x, y, z);
            }
    PUT("$EndNodes\n");
    int np = split ? 2 * GZ : 0, nhex = GX * GY * GZ - np / 2, nq = GX * GY;
    PUT("$Elements\n%d %d 1 %d\n", 3 + (split ? 1 : 0), nhex + np + 2 * nq, nhex + np + 2 * nq);
    int tag = 1;
    PUT("3 1 5 %d\n", nhex);
    for (int k = 0; k < GZ; k++)
        for (int j = 0; j < GY; j++)
            for (int i = 0; i < GX; i++) {
                if (split && i == 0 && j == 0) continue;
                PUT("%d %d %d %d %d %d %d %d %d\n", tag++, gnode(i, j, k), gnode(i + 1, j, k), gnode(i + 1, j + 1, k),
                    gnode(i, j + 1, k), gnode(i, j, k + 1), gnode(i + 1, j, k + 1), gnode(i + 1, j + 1, k + 1),
                    gnode(i, j + 1, k + 1));
            }
    if (split) {
        PUT("3 1 6 %d\n", np);
        for (int k = 0; k < GZ; k++) {
            int h[8] = {gnode(0, 0, k), gnode(1, 0, k), gnode(1, 1, k), gnode(0, 1, k),
                        gnode(0, 0, k + 1), gnode(1, 0, k + 1), gnode(1, 1, k + 1), gnode(0, 1, k + 1)};
            PUT("%d %d %d %d %d %d %d\n", tag, h[0], h[1], h[2], h[4], h[5], h[6]);
            tag++;
            PUT("%d %d %d %d %d %d %d\n", tag++, h[0], h[2], h[3], h[4], h[6], h[7]);
        }
    }
    for (int s = 0; s < 2; s++) {
        int k = s == 0 ? GZ : 0;
        PUT("2 %d 3 %d\n", s + 1, nq);
        for (int j = 0; j < GY; j++)
            for (int i = 0; i < GX; i++)
                PUT("%d %d %d %d %d\n", tag++, gnode(i, j, k), gnode(i + 1, j, k), gnode(i + 1, j + 1, k), gnode(i, j + 1, k));
    }
    PUT("$EndElements\n");
#undef PUT
    t_write_text(path, buf);
}

static const char *MAT = "[mech_material SAND]\nmodel = elastic\nbulk_modulus_pa = 375e6\nshear_modulus_pa = 343e6\n";
static const char *OEDO_BC =
    "[mech_boundary L]\nface = xmin\ntype = roller\n[mech_boundary R]\nface = xmax\ntype = roller\n"
    "[mech_boundary F]\nface = ymin\ntype = roller\n[mech_boundary K]\nface = ymax\ntype = roller\n"
    "[mech_boundary B]\nface = zmin\ntype = roller\n[mech_boundary T]\nface = zmax\ntype = traction\npressure_pa = 1e6\n";

/* Every node against u = (0, 0, -p (z - zmin) / M): the largest error over p H / M. */
static double oedometer_error(ms_model *m, double H)
{
    double M = 375e6 + 4.0 / 3.0 * 343e6, ref = 1e6 * H / M, err = 0;
    const cm_mesh *me = ms_model_mesh(m);
    const double *x = cm_mesh_nodes(me), *u = ms_model_displacement(m);
    double lo[3], hi[3];
    cm_mesh_bounds(me, lo, hi);
    for (int p = 0; p < ms_model_n_nodes(m); p++) {
        double ez = -1e6 * (x[3 * p + 2] - lo[2]) / M;
        err = fmax(err, fmax(fabs(u[3 * p]), fmax(fabs(u[3 * p + 1]), fabs(u[3 * p + 2] - ez))) / ref);
    }
    return err;
}

TEST(ms_gmsh_oedometer_distorted_hexes_and_prisms_closed_form)
{
    char msh[1024], scene[8192];
    snprintf(msh, sizeof msh, "%s/oedo.msh", t_tmpdir());
    write_msh(msh, 1);
    snprintf(scene, sizeof scene, "[mesh]\nfile = oedo.msh\n%s%s", MAT, OEDO_BC);
    ms_model *m = ms_test_model(scene);
    const cm_mesh *me = ms_model_mesh(m);
    CHECK_INT(cm_mesh_n_cells(me), GX * GY * GZ + GZ);
    CHECK_INT(cm_mesh_n_nodes(me), (GX + 1) * (GY + 1) * (GZ + 1));
    const int *top;
    int ntop;
    CHECK(cm_mesh_find_node_set(me, "TOP", &top, &ntop) >= 0);
    CHECK_INT(ntop, (GX + 1) * (GY + 1));
    CHECK(!strcmp(cm_mesh_cell_tag(me, 0), "SAND"));
    /* the zones' volumes sum to the box's (each trilinear volume exact) */
    double v = 0;
    for (int c = 0; c < cm_mesh_n_cells(me); c++) v += cm_mesh_volumes(me)[c];
    CHECK_REL(v, 2.0 * 1.5 * 3.0, 1e-13);
    ms_solve_info si;
    CHECK_MSG(ms_model_solve(m, 0, 0, &si) == CM_OK, "%s", cm_error_msg());
    double err = oedometer_error(m, 3.0);
    t_info("gmsh oedometer, 9 distorted hexahedra + 6 prisms: max nodal error %.2g of p H / M", err);
    CHECK(err < 1e-10);
    ms_model_free(m);
    /* the program: mechsim run's summary gives the top's settlement p H / M, its XDMF the
     * true hexahedra */
    char out[8192], path[1024];
    snprintf(path, sizeof path, "%s/scene.ini", t_tmpdir());
    CHECK_INT(t_run(out, sizeof out, "%s/mechsim run %s --out %s/run", t_bin(), path, t_tmpdir()), 0);
    snprintf(path, sizeof path, "%s/run/summary.json", t_tmpdir());
    FILE *f = fopen(path, "r");
    CHECK(f != NULL);
    size_t n = fread(out, 1, sizeof out - 1, f);
    fclose(f);
    out[n] = 0;
    const char *k = strstr(out, "\"settlement_top_max_m\":");
    double settle = NAN;
    CHECK_MSG(k && sscanf(k + strlen("\"settlement_top_max_m\":"), "%lf", &settle) == 1, "%s", out);
    CHECK_REL(settle, 1e6 * 3.0 / (375e6 + 4.0 / 3.0 * 343e6), 1e-10);
    snprintf(path, sizeof path, "%s/run/results.xmf", t_tmpdir());
    f = fopen(path, "r");
    CHECK(f != NULL);
    n = fread(out, 1, sizeof out - 1, f);
    fclose(f);
    out[n] = 0;
    CHECK_MSG(strstr(out, "TopologyType=\"Hexahedron\" NumberOfElements=\"15\""), "%s", out);
}

TEST(ms_gmsh_patch_test_linear_field_exact)
{
    char msh[1024], scene[4096];
    snprintf(msh, sizeof msh, "%s/patch.msh", t_tmpdir());
    write_msh(msh, 1);
    snprintf(scene, sizeof scene, "[mesh]\nfile = patch.msh\n%s", MAT);
    ms_model *m = ms_test_model(scene);
    const cm_mesh *me = ms_model_mesh(m);
    const double *x = cm_mesh_nodes(me);
    double E[3][3] = {{1e-3, 2e-4, -3e-4}, {2e-4, -5e-4, 1e-4}, {-3e-4, 1e-4, 2e-3}}, lo[3], hi[3];
    cm_mesh_bounds(me, lo, hi);
    int nn = ms_model_n_nodes(m), interior = 0;
    for (int p = 0; p < nn; p++) {
        int bnd = 0;
        for (int d = 0; d < 3; d++) bnd |= fabs(x[3 * p + d] - lo[d]) < 1e-12 || fabs(x[3 * p + d] - hi[d]) < 1e-12;
        if (!bnd) { interior++; continue; }
        for (int c = 0; c < 3; c++)
            CHECK(ms_model_prescribe(m, p, c, E[c][0] * x[3 * p] + E[c][1] * x[3 * p + 1] + E[c][2] * x[3 * p + 2]) == CM_OK);
    }
    CHECK_INT(interior, (GX - 1) * (GY - 1) * (GZ - 1));
    ms_solve_info si;
    CHECK_MSG(ms_model_solve(m, 0, 0, &si) == CM_OK, "%s", cm_error_msg());
    const double *u = ms_model_displacement(m);
    double err = 0;
    for (int p = 0; p < nn; p++)
        for (int c = 0; c < 3; c++)
            err = fmax(err, fabs(u[3 * p + c] - (E[c][0] * x[3 * p] + E[c][1] * x[3 * p + 1] + E[c][2] * x[3 * p + 2])));
    /* the zone strain is E everywhere */
    double eps[6], es = 0;
    const double Ev[6] = {E[0][0], E[1][1], E[2][2], 2 * E[0][1], 2 * E[1][2], 2 * E[2][0]};
    for (int z = 0; z < ms_model_n_zones(m); z++) {
        ms_model_zone_strain(m, z, eps);
        for (int k = 0; k < 6; k++) es = fmax(es, fabs(eps[k] - Ev[k]));
    }
    t_info("patch test on distorted hexahedra and prisms: displacement error %.2g m, strain error %.2g", err, es);
    CHECK(err < 1e-13);
    CHECK(es < 1e-12);
    ms_model_free(m);
}

/* A corner-point grid: vertical pillars, interior ones moved off the lattice; flat top and
 * base, the layer boundaries between them dipping (so every cell is a general hexahedron). */
static void write_grdecl(const char *path)
{
    enum { NX = 3, NY = 2, NZ = 3 };
    static char buf[65536];
    size_t o = 0;
#define PUT(...) (o += (size_t)snprintf(buf + o, sizeof buf - o, __VA_ARGS__))
    PUT("SPECGRID\n%d %d %d 1 F /\nCOORD\n", NX, NY, NZ);
    double px[NY + 1][NX + 1], py[NY + 1][NX + 1];
    for (int j = 0; j <= NY; j++)
        for (int i = 0; i <= NX; i++) {
            px[j][i] = 100.0 * i + (i > 0 && i < NX ? 17.0 * (j - 0.7) : 0);
            py[j][i] = 80.0 * j + (j > 0 && j < NY ? 11.0 * (i - 1.2) : 0);
            PUT("%.17g %.17g 1000 %.17g %.17g 1100 ", px[j][i], py[j][i], px[j][i], py[j][i]);
        }
    PUT("/\nZCORN\n");
    /* depth of layer boundary k (0 top .. NZ base) at a point: top 1000, base 1060 flat */
    for (int k = 0; k < NZ; k++)
        for (int t = 0; t < 2; t++)
            for (int j = 0; j < NY; j++)
                for (int b = 0; b < 2; b++)
                    for (int i = 0; i < NX; i++)
                        for (int a = 0; a < 2; a++) {
                            int kk = k + t, ii = i + a, jj = j + b;
                            double d = 1000.0 + 20.0 * kk;
                            if (kk > 0 && kk < NZ) d += 0.05 * px[jj][ii] - 0.03 * py[jj][ii];
                            PUT("%.17g ", d);
                        }
    PUT("/\n");
#undef PUT
    t_write_text(path, buf);
}

TEST(ms_grdecl_dipping_layers_oedometer_closed_form)
{
    char g[1024], scene[8192];
    snprintf(g, sizeof g, "%s/dip.grdecl", t_tmpdir());
    write_grdecl(g);
    snprintf(scene, sizeof scene, "[mesh]\nfile = dip.grdecl\n%s%s", MAT, OEDO_BC);
    ms_model *m = ms_test_model(scene);
    CHECK_INT(ms_model_n_zones(m), 18);
    CHECK_INT(ms_model_n_nodes(m), 4 * 3 * 4);
    ms_solve_info si;
    CHECK_MSG(ms_model_solve(m, 0, 0, &si) == CM_OK, "%s", cm_error_msg());
    double err = oedometer_error(m, 60.0);
    t_info("corner-point oedometer, dipping layers on irregular pillars: max nodal error %.2g of p H / M", err);
    CHECK(err < 1e-10);
    ms_model_free(m);
}

TEST(ms_general_mesh_refusals)
{
    /* a TOUGH MESH has no mechanics geometry: said, exit code 2 (columns of tough_mesh.h) */
    char p[1024], text[2048];
    snprintf(p, sizeof p, "%s/MESH", t_tmpdir());
    snprintf(text, sizeof text, "ELEME\n%-5s%5s%5s%-5s%10s\n%-5s%5s%5s%-5s%10s\n\nCONNE\n%-5s%-5s%5s%5s%5s%5s%10s%10s%10s%10s\n\n",
             "A11 1", "", "", "SAND", "1.0E+0", "A11 2", "", "", "SAND", "1.0E+0", "A11 1", "A11 2", "", "", "", "1",
             "5.0E-1", "5.0E-1", "1.0E+0", "0.0");
    t_write_text(p, text);
    char scene[4096];
    snprintf(scene, sizeof scene, "[mesh]\nfile = MESH\nformat = tough\n%s", MAT);
    const char *msg = ms_test_model_fails(scene, CM_ERR_INPUT);
    CHECK_MSG(strstr(msg, "mechanics mesh") && strstr(msg, "TOUGH"), "%s", msg);
    /* geostatic stress on a mesh from a file takes one bulk density (no columns to sum) */
    char msh[1024];
    snprintf(msh, sizeof msh, "%s/oedo.msh", t_tmpdir());
    write_msh(msh, 0);
    snprintf(scene, sizeof scene, "[mesh]\nfile = oedo.msh\n[mechanics]\ngravity_m_s2 = 9.81\n"
             "[mech_material SAND]\nmodel = elastic\nbulk_modulus_pa = 1e9\nshear_modulus_pa = 1e9\ndensity_kg_m3 = 2000\n"
             "[mech_material B]\nmodel = elastic\nbulk_modulus_pa = 1e9\nshear_modulus_pa = 1e9\ndensity_kg_m3 = 1800\n"
             "region_m = -1 3 -1 3 2 4\n[mech_initial]\nstress = geostatic\n");
    msg = ms_test_model_fails(scene, CM_ERR_INPUT);
    CHECK_MSG(strstr(msg, "one bulk density"), "%s", msg);
    /* the coupler refuses the TOUGH MESH before it starts, exit 2 */
    char cp[1024], out[4096];
    snprintf(cp, sizeof cp, "%s/cp.ini", t_tmpdir());
    snprintf(scene, sizeof scene, "[run]\nt_end_d = 1\n[mesh]\nfile = MESH\n%s[coupling]\nscheme = jacobian\n", MAT);
    t_write_text(cp, scene);
    CHECK_INT(t_run(out, sizeof out, "%s/coupler check %s", t_bin(), cp), 2);
    CHECK_MSG(strstr(out, "coupling needs a mechanics mesh"), "%s", out);
}

TEST(ms_general_mesh_sav_round_trip_continues_exactly)
{
    /* the SAV (1.2) holds the general mesh: read back, the model is the same to the bit and
     * a further load step from it gives the same displacements as from the original */
    char msh[1024], scene[8192], sav[1024], sav2[1024];
    snprintf(msh, sizeof msh, "%s/oedo.msh", t_tmpdir());
    write_msh(msh, 1);
    snprintf(scene, sizeof scene, "[mesh]\nfile = oedo.msh\n%s%s", MAT, OEDO_BC);
    ms_model *m = ms_test_model(scene);
    ms_solve_info si;
    CHECK_MSG(ms_model_solve(m, 0, 0, &si) == CM_OK, "%s", cm_error_msg());
    snprintf(sav, sizeof sav, "%s/a.sav", t_tmpdir());
    CHECK_MSG(ms_sav_write(m, sav, NULL) == CM_OK, "%s", cm_error_msg());
    CHECK_MSG(ex_sav_check(sav, NULL) == CM_OK, "exchange's SAV check: %s", cm_error_msg());
    ms_model *r = NULL, *c = NULL;
    CHECK_MSG(ms_sav_read(sav, &r) == CM_OK, "%s", cm_error_msg());
    CHECK_MSG(ms_sav_clone(r, &c) == CM_OK, "%s", cm_error_msg());
    const cm_mesh *a = ms_model_mesh(m), *b = ms_model_mesh(r);
    CHECK_INT(cm_mesh_n_nodes(b), cm_mesh_n_nodes(a));
    CHECK_INT(cm_mesh_n_cells(b), cm_mesh_n_cells(a));
    CHECK(!memcmp(cm_mesh_nodes(a), cm_mesh_nodes(b), sizeof(double) * 3 * (size_t)cm_mesh_n_nodes(a)));
    CHECK(!memcmp(cm_mesh_cell_nodes(a), cm_mesh_cell_nodes(b), sizeof(int) * 8 * (size_t)cm_mesh_n_cells(a)));
    CHECK(!memcmp(cm_mesh_centers(a), cm_mesh_centers(b), sizeof(double) * 3 * (size_t)cm_mesh_n_cells(a)));
    /* a pore-pressure change, solved from the original, the read-back and the clone */
    int nz = ms_model_n_zones(m);
    double *p = malloc(sizeof(double) * (size_t)nz);
    for (int z = 0; z < nz; z++) p[z] = 2e5;
    ms_model *all[3] = {m, r, c};
    for (int k = 0; k < 3; k++) {
        CHECK(ms_model_set_pore_pressure(all[k], p) == CM_OK);
        CHECK_MSG(ms_model_solve(all[k], 0, 0, &si) == CM_OK, "%s", cm_error_msg());
    }
    int nd = 3 * ms_model_n_nodes(m);
    CHECK(!memcmp(ms_model_displacement(m), ms_model_displacement(r), sizeof(double) * (size_t)nd));
    CHECK(!memcmp(ms_model_displacement(m), ms_model_displacement(c), sizeof(double) * (size_t)nd));
    snprintf(sav2, sizeof sav2, "%s/b.sav", t_tmpdir());
    CHECK(ms_sav_write(r, sav2, NULL) == CM_OK);
    CHECK(ex_sav_check(sav2, NULL) == CM_OK);
    /* `restore -` in place on the general mesh (ms_sav_clone_into; tests/mechsim/test_ms_restore.c
     * for every member): the read-back model, moved by another load, takes c's state back into
     * its own arrays; a solve from it then equals one from a clone of c, to the bit */
    for (int z = 0; z < nz; z++) p[z] = 5e5;
    CHECK(ms_model_set_pore_pressure(r, p) == CM_OK);
    CHECK_MSG(ms_model_solve(r, 0, 0, &si) == CM_OK, "%s", cm_error_msg());
    ms_model *x = r, *cc = NULL;
    CHECK_INT(ms_sav_clone_into(&x, c), CM_OK);
    CHECK_MSG(x == r, "the same general mesh: restored in place");
    CHECK_INT(ms_sav_clone(c, &cc), CM_OK);
    if (cc) {
        CHECK(!memcmp(ms_model_displacement(x), ms_model_displacement(cc), sizeof(double) * (size_t)nd));
        CHECK(ms_model_set_pore_pressure(x, p) == CM_OK && ms_model_set_pore_pressure(cc, p) == CM_OK);
        CHECK_MSG(ms_model_solve(x, 0, 0, &si) == CM_OK && ms_model_solve(cc, 0, 0, &si) == CM_OK, "%s", cm_error_msg());
        CHECK(!memcmp(ms_model_displacement(x), ms_model_displacement(cc), sizeof(double) * (size_t)nd));
        CHECK(memcmp(ms_model_displacement(x), ms_model_displacement(c), sizeof(double) * (size_t)nd) != 0);
    }
    ms_model_free(cc);
    free(p);
    ms_model_free(m);
    ms_model_free(r);
    ms_model_free(c);
}

TEST(ms_grdecl_dipping_hl_case_is_valid_and_conforming)
{
    /* the case's scene is valid for both programs, and its grid is one conforming mesh: 3000
     * zones on the (20+1)(10+1)(15+1) = 3696 shared corner nodes of its pillars */
    char out[4096];
    CHECK_INT(t_run(out, sizeof out, "%s/coupler check cases/grdecl-dipping-hl.ini", t_bin()), 0);
    ms_model *m = NULL;
    CHECK_MSG(ms_model_load("cases/grdecl-dipping-hl.ini", &m) == CM_OK, "%s", cm_error_msg());
    CHECK_INT(ms_model_n_zones(m), 3000);
    CHECK_INT(ms_model_n_nodes(m), 21 * 11 * 16);
    ms_model_free(m);
}
