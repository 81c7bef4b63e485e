/* test_ms_restore.c - `restore -` and `accept` in place (mechsim/sav.c ms_sav_clone_into):
 * the model in hand, when it has the accepted model's mesh, takes the accepted state into its
 * own arrays instead of being freed and rebuilt. Oracle: ms_sav_clone (what ms_sav_read of
 * ms_sav_write builds, tests/mechsim/test_ms_protocol.c's h5diff round trip). The two must be
 * the same model to the bit: the copy is memcpy of the same arrays and the mesh-derived
 * members come from the same arithmetic on the same coordinates, so a memcmp is the right
 * comparison (no floating-point operation lies between them); then a solve from each, with
 * fresh workspaces, gives the same state to the bit (the same code on the same inputs). */
#include "tests/testlib.h"
#include "tests/mechsim/test_ms_util.h"
#include "mechsim/model.h"
#include "mechsim/ms_internal.h"
#include "mechsim/sav.h"
#include "mechsim/history.h"
#include "common/status.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *SCENE =
    "[mesh]\ngeometry = rz\nnx = 5\nnz = 4\norigin_x_m = 0.1\nlength_x_m = 10\ngrowth_x = 1.3\nlength_z_m = %g\n"
    "[mech_material HBS]\nmodel = mohr-coulomb\nbulk_modulus_pa = 85.6e6\nshear_modulus_pa = 78.3e6\n"
    "bulk_modulus_per_solid_sat_pa = 578.8e6\nshear_modulus_per_solid_sat_pa = 529.4e6\n"
    "cohesion_pa = 0.29e6\ncohesion_per_solid_sat_pa = 1.68e6\nfriction_deg = 30\n"
    "porosity_model = poroelastic\nporosity = 0.4\nperm_exponent = 5\n"
    "[mech_initial]\nstress = uniform\nstress_xx_pa = -7.5e6\nstress_yy_pa = -7.5e6\nstress_zz_pa = -10e6\n"
    "pore_pressure_pa = 5e6\nsat_hydrate = 0.5\ntemperature_k = 285\n"
    "[mech_boundary W]\nface = xmin\ntype = roller\n[mech_boundary F]\nface = xmax\ntype = roller\n"
    "[mech_boundary B]\nface = zmin\ntype = roller\n"
    "[mech_boundary T]\nface = zmax\ntype = traction\npressure_pa = 10e6\n"
    "[monitor MID]\ncell_xyz_m = 1 0 2\n";

#define SAME(a, b, n, what) \
    CHECK_MSG(!memcmp((a), (b), sizeof *(a) * (size_t)(n)), "%s: %s differs", tag, what)

/* Every member a clone sets, compared (capacities excepted: a history's room to grow). */
static void check_same_model(const ms_model *x, const ms_model *y, const char *tag)
{
    CHECK_MSG(!strcmp(x->scene, y->scene), "%s: scene", tag);
    CHECK_MSG(x->geom == y->geom && x->general == y->general && !memcmp(x->n, y->n, sizeof x->n), "%s: mesh kind", tag);
    CHECK_MSG(x->nn == y->nn && x->nz == y->nz && x->dim == y->dim && x->npz == y->npz && x->ngp == y->ngp &&
              x->ndof_e == y->ndof_e, "%s: sizes", tag);
    if (x->nn != y->nn || x->nz != y->nz || x->ngp != y->ngp || x->dim != y->dim) return;
    CHECK_MSG(x->ek.dim == y->ek.dim && x->ek.axi == y->ek.axi && x->ek.bbar == y->ek.bbar &&
              x->ek.thickness_m == y->ek.thickness_m, "%s: element", tag);
    for (int a = 0; a < 3; a++) SAME(x->edges[a], y->edges[a], x->n[a] + 1, "edges");
    SAME(cm_mesh_nodes(x->mesh), cm_mesh_nodes(y->mesh), 3 * x->nn, "mesh nodes");
    SAME(cm_mesh_cell_nodes(x->mesh), cm_mesh_cell_nodes(y->mesh), x->npz * x->nz, "mesh cells");
    SAME(x->lo, y->lo, 3, "box lo");
    SAME(x->hi, y->hi, 3, "box hi");
    SAME(x->node_side, y->node_side, x->nn, "node sides");
    SAME(x->side_n, y->side_n, 6, "side counts");
    for (int f = 0; f < 6; f++) {
        SAME(x->side_zone[f], y->side_zone[f], x->side_n[f], "side zones");
        SAME(x->side_face[f], y->side_face[f], x->side_n[f], "side faces");
    }
    CHECK_MSG(x->ratio_target == y->ratio_target && x->ratio_kind == y->ratio_kind && x->max_newton == y->max_newton &&
              x->substeps == y->substeps && x->max_cuts == y->max_cuts && x->plasticity == y->plasticity &&
              x->gravity_m_s2 == y->gravity_m_s2 && x->temperature_ref_k == y->temperature_ref_k &&
              x->max_disp_m == y->max_disp_m && x->linear_solver == y->linear_solver && x->fault == y->fault &&
              x->reset_displacement == y->reset_displacement && x->layer_mat == y->layer_mat &&
              !memcmp(&x->well_zmin_m, &y->well_zmin_m, sizeof x->well_zmin_m) &&
              !memcmp(&x->well_zmax_m, &y->well_zmax_m, sizeof x->well_zmax_m), "%s: control", tag);
    CHECK_MSG(x->n_mat == y->n_mat && x->n_bc == y->n_bc, "%s: counts of materials, boundaries", tag);
    if (x->n_mat == y->n_mat) SAME(x->mat, y->mat, x->n_mat, "materials");
    if (x->n_bc == y->n_bc) SAME(x->bc, y->bc, x->n_bc, "boundaries");
    size_t nz = (size_t)x->nz, ng = nz * (size_t)x->ngp, nd = (size_t)x->nn * (size_t)x->dim;
    SAME(x->zmat, y->zmat, nz, "zone materials");
    const double *const zx[] = {x->K, x->G, x->coh, x->pp, x->temp, x->sh, x->si, x->pp_t, x->temp_t, x->pp0,
                                x->temp0, x->poro, x->ev_last, x->pp_last};
    const double *const zy[] = {y->K, y->G, y->coh, y->pp, y->temp, y->sh, y->si, y->pp_t, y->temp_t, y->pp0,
                                y->temp0, y->poro, y->ev_last, y->pp_last};
    for (size_t i = 0; i < sizeof zx / sizeof zx[0]; i++) SAME(zx[i], zy[i], nz, "a zone array");
    SAME(x->sig, y->sig, 6 * ng, "stress");
    SAME(x->eps, y->eps, 6 * ng, "strain");
    SAME(x->epsp, y->epsp, 6 * ng, "plastic strain");
    SAME(x->epeq, y->epeq, ng, "equivalent plastic strain");
    SAME(x->flags, y->flags, ng, "plastic flags");
    SAME(x->u, y->u, nd, "displacement");
    SAME(x->u_presc, y->u_presc, nd, "prescribed displacement");
    CHECK_MSG(x->n_solves == y->n_solves && x->n_newton == y->n_newton && x->n_substeps_done == y->n_substeps_done &&
              x->n_cuts == y->n_cuts && x->last_status == y->last_status && x->step == y->step &&
              x->iteration == y->iteration && !memcmp(&x->last_ratio, &y->last_ratio, sizeof x->last_ratio) &&
              x->time_s == y->time_s && x->dt_s == y->dt_s && !strcmp(x->scheme, y->scheme), "%s: counters", tag);
    CHECK_MSG(x->n_hist == y->n_hist, "%s: %d histories, expected %d", tag, x->n_hist, y->n_hist);
    for (int i = 0; i < x->n_hist && x->n_hist == y->n_hist; i++) {
        const ms_history *a = &x->hist[i], *b = &y->hist[i];
        CHECK_MSG(!strcmp(a->name, b->name) && a->kind == b->kind && a->index == b->index && a->comp == b->comp &&
                  a->n == b->n && a->cap >= a->n, "%s: history %d", tag, i);
        if (a->n == b->n) SAME(a->v, b->v, a->n, "history values");
    }
}

static void set_pressure(ms_model *m, double dp)
{
    int nz = ms_model_n_zones(m);
    double *p = malloc(sizeof(double) * (size_t)nz);
    CHECK(p != NULL);
    if (!p) return;
    for (int z = 0; z < nz; z++) p[z] = ms_model_zone_pore_pressure(m, z) + dp * (1.0 + 0.1 * (z % 3));
    CHECK_INT(ms_model_set_pore_pressure(m, p), CM_OK);
    free(p);
}

static void solve_ok(ms_model *m, const char *what)
{
    ms_solve_info si;
    CHECK_MSG(ms_model_solve(m, 1e-10, 0, &si) == CM_OK, "%s: %s", what, cm_error_msg());
    CHECK_INT(ms_history_record(m), CM_OK);   /* as a batch's solve does (batch.c) */
}

TEST(ms_restore_in_place_equals_a_clone_and_continues_the_same)
{
    char scene[4096];
    snprintf(scene, sizeof scene, SCENE, 8.0);
    ms_model *w = ms_test_model(scene);
    if (!w) return;
    solve_ok(w, "initial");
    ms_model *acc = NULL;
    CHECK_INT(ms_sav_clone_into(&acc, w), CM_OK);     /* `accept` with none yet: a clone */
    CHECK(acc != NULL && acc != w);
    if (!acc) return;
    CHECK_MSG(acc->n_hist > 0, "the scene's monitor gives histories (%d)", acc->n_hist);
    /* the iterations after it move the model in hand: a depletion that yields (flags, plastic
     * strain), more solves than the accepted model's histories have room for */
    for (int k = 0; k < 12; k++) {
        set_pressure(w, -2e6);
        solve_ok(w, "iteration");
    }
    CHECK_MSG(memcmp(w->u, acc->u, sizeof(double) * (size_t)w->nn * w->dim) != 0, "the iterations moved nothing");
    int yielded = 0;
    for (int z = 0; z < w->nz; z++) yielded += ms_model_zone_flags(w, z) != 0;
    CHECK_MSG(yielded > 0, "no zone yielded: the plastic state is not exercised");
    ms_model *before = w;
    CHECK_INT(ms_sav_clone_into(&w, acc), CM_OK);     /* `restore -` */
    CHECK_MSG(w == before, "the same mesh: restored in place, not rebuilt");
    ms_model *c = NULL;
    CHECK_INT(ms_sav_clone(acc, &c), CM_OK);
    if (!c) return;
    check_same_model(w, c, "in place vs clone");
    /* and from here both go on the same: a load step, then `accept` in place into acc */
    set_pressure(w, -1e6);
    set_pressure(c, -1e6);
    solve_ok(w, "after in place");
    solve_ok(c, "after clone");
    check_same_model(w, c, "solved after in place vs after clone");
    ms_model *acc_before = acc;
    CHECK_INT(ms_sav_clone_into(&acc, w), CM_OK);     /* `accept` */
    CHECK(acc == acc_before);
    check_same_model(acc, c, "accepted in place vs clone");
    /* an accept of a model with more history values than the accepted one has room for
     * (a clone's n + 8): grown in place */
    for (int k = 0; k < 12; k++) {
        set_pressure(w, 1e5);
        solve_ok(w, "more solves");
    }
    CHECK_MSG(w->hist[0].n > acc->hist[0].cap, "%d values, room for %d", w->hist[0].n, acc->hist[0].cap);
    CHECK_INT(ms_sav_clone_into(&acc, w), CM_OK);
    CHECK(acc == acc_before);
    ms_model *c2 = NULL;
    CHECK_INT(ms_sav_clone(w, &c2), CM_OK);
    if (c2) check_same_model(acc, c2, "accepted with grown histories vs clone");
    ms_model_free(c2);
    /* a model of another mesh (twice as tall) is replaced by a clone */
    snprintf(scene, sizeof scene, SCENE, 16.0);
    ms_model *o = ms_test_model(scene);
    if (o) {
        ms_model *o_before = o;
        CHECK_INT(ms_sav_clone_into(&o, acc), CM_OK);
        CHECK_MSG(o != o_before, "another mesh: a clone replaces the model");
        ms_model *c3 = NULL;
        CHECK_INT(ms_sav_clone(acc, &c3), CM_OK);
        if (c3) check_same_model(o, c3, "other mesh replaced vs clone");
        ms_model_free(c3);
        ms_model_free(o);
    }
    ms_model_free(c);
    ms_model_free(acc);
    ms_model_free(w);
}

/* The Gauss weights a model keeps with its mesh (model.c build_weights) are the element's
 * (ms_elem_weights on the zone's corners, computed here), and the coupling's per-zone
 * averages (coupling.c zone_ev_sm: ms_model_zone_strain_stress) are the separate averages'
 * values: the same numbers by the same code, so memcmp. A loaded, partly yielded r-z model
 * (graded rings: every zone's weights differ) and a 3-D block. */
TEST(ms_zone_weights_kept_and_averages_equal_the_separate_ones)
{
    char scene[4096];
    snprintf(scene, sizeof scene, SCENE, 8.0);
    const char *block =
        "[mesh]\nnx = 3\nny = 2\nnz = 2\nlength_x_m = 3\ngrowth_x = 1.4\ndy_m = 1\ndz_m = 1\n"
        "[mech_material R]\nmodel = elastic\nbulk_modulus_pa = 2e9\nshear_modulus_pa = 1e9\n"
        "[mech_boundary B]\nface = zmin\ntype = fixed\n[mech_boundary T]\nface = zmax\ntype = traction\npressure_pa = 1e6\n"
        "[mech_boundary L]\nface = xmin\ntype = roller\n[mech_boundary F]\nface = ymin\ntype = roller\n";
    const char *scenes[2] = {scene, block};
    for (int g = 0; g < 2; g++) {
        ms_model *m = ms_test_model(scenes[g]);
        if (!m) return;
        solve_ok(m, "load");
        if (g == 0) { set_pressure(m, -3e6); solve_ok(m, "depletion"); }
        int differ = 0, moved = 0, wdiffer = 0;
        for (int z = 0; z < ms_model_n_zones(m); z++) {
            double xe[3 * MS_MAX_NPZ], w[MS_MAX_NGP], vol;
            CHECK_INT(ms_zone_coords(m, z, xe), CM_OK);
            CHECK_INT(ms_elem_weights(&m->ek, xe, w, &vol), CM_OK);
            wdiffer += memcmp(w, m->zone_w + (size_t)z * m->ngp, sizeof(double) * (size_t)m->ngp) != 0 ||
                       vol != m->zone_vol[z] || !(vol > 0);
            double e[6], s[6], e1[6], s1[6];
            ms_model_zone_strain_stress(m, z, e, s);
            ms_model_zone_strain(m, z, e1);
            ms_model_zone_stress(m, z, 1, s1);
            differ += memcmp(e, e1, sizeof e) != 0 || memcmp(s, s1, sizeof s) != 0;
            moved += e1[0] + e1[1] + e1[2] != 0;
        }
        CHECK_MSG(wdiffer == 0, "scene %d: %d zones' kept weights differ from the element's", g, wdiffer);
        CHECK_MSG(differ == 0, "scene %d: %d zones differ", g, differ);
        CHECK_MSG(moved > 0, "scene %d: no zone strained", g);
        ms_model_free(m);
    }
}
