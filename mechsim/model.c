/* model.c - the mechanical model's storage, coupling inputs and accessors (see model.h;
 * construction from a scene is scene_mech.c's, the solve solve.c's). */
#include "mechsim/model.h"
#include "mechsim/ms_internal.h"
#include "common/status.h"
#include "common/hugepage.h"

#include <math.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>

void ms_model_free(ms_model *m)
{
    if (!m) return;
    cm_mesh_free(m->mesh);
    for (int a = 0; a < 3; a++) free(m->edges[a]);
    free(m->node_side);
    for (int f = 0; f < 6; f++) { free(m->side_zone[f]); free(m->side_face[f]); }
    free(m->zone_w); free(m->zone_vol);
    free(m->mat); free(m->zmat); free(m->bc);
    free(m->K); free(m->G); free(m->coh);
    free(m->pp); free(m->temp); free(m->sh); free(m->si);
    free(m->pp_t); free(m->temp_t); free(m->pp0); free(m->temp0);
    free(m->poro); free(m->ev_last); free(m->pp_last);
    free(m->sig); free(m->eps); free(m->epsp); free(m->epeq); free(m->flags);
    free(m->u); free(m->u_presc);
    for (int i = 0; i < m->n_hist; i++) free(m->hist[i].v);
    free(m->hist);
    free(m);
}

/* The box's sides: which nodes lie on each (within 1e-8 of the extent, common/mesh.h) and
 * which zone faces (all their nodes on it). A structured mesh takes its own face lists, in
 * their order, so its loads sum as before. */
static int build_sides(ms_model *m)
{
    free(m->node_side);
    for (int f = 0; f < 6; f++) { free(m->side_zone[f]); free(m->side_face[f]); m->side_zone[f] = m->side_face[f] = NULL; }
    cm_mesh_bounds(m->mesh, m->lo, m->hi);
    for (int a = 0; a < 3 && !m->general; a++) { /* the edges: a plane mesh's nodes lie at y = 0 */
        m->lo[a] = m->edges[a][0];
        m->hi[a] = m->edges[a][m->n[a]];
    }
    unsigned char *mask = malloc((size_t)m->nn + 1);
    m->node_side = calloc((size_t)m->nn + 1, 1);
    if (!mask || !m->node_side) { free(mask); CM_FAIL(CM_ERR_NOMEM, "out of memory"); }
    int nlf = m->dim == 2 ? 4 : 6, nfn = m->dim == 2 ? 2 : 4;
    const int *cn = cm_mesh_cell_nodes(m->mesh);
    for (int f = 0; f < 6; f++) {
        if (m->general) {
            cm_mesh_side_nodes(m->mesh, (cm_face)f, mask);
        } else {
            memset(mask, 0, (size_t)m->nn);
            int nyn = m->dim == 3 ? m->n[1] + 1 : 1;
            for (int k = 0; k <= m->n[2]; k++)
                for (int j = 0; j < nyn; j++)
                    for (int i = 0; i <= m->n[0]; i++) {
                        int on = f == CM_FACE_XMIN ? i == 0 : f == CM_FACE_XMAX ? i == m->n[0] : f == CM_FACE_YMIN ? j == 0
                                 : f == CM_FACE_YMAX ? j == m->n[1] : f == CM_FACE_ZMIN ? k == 0 : k == m->n[2];
                        if (on) mask[cm_mesh_node_index(m->mesh, i, j, k)] = 1;
                    }
        }
        for (int p = 0; p < m->nn; p++) m->node_side[p] |= (unsigned char)(mask[p] << f);
        int cap = 16, n = 0;
        m->side_zone[f] = malloc(sizeof(int) * (size_t)cap);
        m->side_face[f] = malloc(sizeof(int) * (size_t)cap);
        if (!m->side_zone[f] || !m->side_face[f]) { free(mask); CM_FAIL(CM_ERR_NOMEM, "out of memory"); }
        const int *cells = NULL;
        const double *ar, *ds;
        int nf = 0;
        if (!m->general) CM_TRY(cm_mesh_face(m->mesh, (cm_face)f, &cells, &ar, &ds, &nf));
        for (int i = 0; i < (m->general ? m->nz * nlf : nf); i++) {
            int z = m->general ? i / nlf : cells[i], lf = m->general ? i % nlf : f;
            if (m->dim == 2 && !m->general && (f == CM_FACE_YMIN || f == CM_FACE_YMAX)) break;
            if (m->general) {
                int all = 1;
                for (int a = 0; a < nfn && all; a++) all = mask[cn[(size_t)z * m->npz + ms_elem_face_node(&m->ek, lf, a)]];
                if (!all) continue;
            }
            if (n == cap) {
                cap *= 2;
                int *a = realloc(m->side_zone[f], sizeof(int) * (size_t)cap), *b = a ? realloc(m->side_face[f], sizeof(int) * (size_t)cap) : NULL;
                if (a) m->side_zone[f] = a;
                if (b) m->side_face[f] = b;
                if (!a || !b) { free(mask); CM_FAIL(CM_ERR_NOMEM, "out of memory"); }
            }
            m->side_zone[f][n] = z;
            m->side_face[f][n] = lf;
            n++;
        }
        m->side_n[f] = n;
    }
    free(mask);
    return CM_OK;
}

/* Every zone's Gauss weights and volume, once per mesh: the zone averages (strain, stress,
 * the coupling's fields each call) read them instead of forming the Jacobians again. A zone
 * whose Jacobian fails (degenerate) averages with equal weights. */
static int build_weights(ms_model *m)
{
    free(m->zone_w);
    free(m->zone_vol);
    m->zone_w = malloc(sizeof(double) * ((size_t)m->nz * (size_t)m->ngp + 1));
    m->zone_vol = malloc(sizeof(double) * ((size_t)m->nz + 1));
    if (!m->zone_w || !m->zone_vol) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    for (int z = 0; z < m->nz; z++) {
        double xe[3 * MS_MAX_NPZ], *w = m->zone_w + (size_t)z * m->ngp;
        ms_zone_coords(m, z, xe);
        if (ms_elem_weights(&m->ek, xe, w, &m->zone_vol[z]) != CM_OK) {
            for (int i = 0; i < m->ngp; i++) w[i] = 1.0;
            m->zone_vol[z] = m->ngp;
            cm_error_clear();
        }
    }
    return CM_OK;
}

int ms_model_build_mesh(ms_model *m)
{
    if (!m->general) {
        const double *e[3] = {m->edges[0], m->edges[1], m->edges[2]};
        cm_mesh_free(m->mesh);
        m->mesh = NULL;
        CM_TRY(cm_mesh_create((cm_geometry)m->geom, m->n, e, &m->mesh));
    } else {
        if (!m->mesh || !cm_mesh_has_mech_geometry(m->mesh) || cm_mesh_nodes_per_cell(m->mesh) != 8)
            CM_FAIL(CM_ERR_INPUT, "mechsim: a general mesh needs hexahedra with their true, shared corner nodes");
        m->geom = CM_GEOM_CARTESIAN;
        cm_mesh_dims(m->mesh, m->n);
    }
    m->dim = cm_mesh_mech_dim(m->mesh);
    m->ek.dim = m->dim;
    m->ek.axi = (m->geom == CM_GEOM_RZ);
    m->ek.thickness_m = m->general ? 1.0 : m->edges[1][1] - m->edges[1][0];
    m->npz = ms_elem_npz(&m->ek);
    m->ngp = ms_elem_ngp(&m->ek);
    m->ndof_e = ms_elem_ndof(&m->ek);
    m->nn = cm_mesh_n_nodes(m->mesh);
    m->nz = cm_mesh_n_cells(m->mesh);
    CM_TRY(build_sides(m));
    return build_weights(m);
}

int ms_model_general_mesh(ms_model *m, int nn, const double *nodes, int nz, const int *cells, const double *vol,
                          const double *ctr)
{
    cm_mesh_spec sp = {.n_cells = nz, .volumes_m3 = vol, .centers_m = ctr, .nodes_per_cell = 8, .n_nodes = nn,
                       .nodes_m = nodes, .cell_nodes = cells, .mech_geometry = 1};
    cm_mesh *me = NULL;
    CM_TRY(cm_mesh_create_general(&sp, &me));
    cm_mesh_free(m->mesh);
    m->mesh = me;
    m->general = 1;
    return ms_model_build_mesh(m);
}

double ms_model_extent(const ms_model *m)
{
    double e = 0.0;
    for (int a = 0; a < 3; a++) e = fmax(e, m->hi[a] - m->lo[a]);
    return e;
}

/* huge pages for the large arrays (the Gauss point state: 25 MB each at 40^3; common/hugepage.h) */
#define ALLOC(p, n) do { (p) = cm_hugepage_advise(calloc(((size_t)(n)) > 0 ? ((size_t)(n)) : 1u, sizeof *(p)), sizeof *(p) * (size_t)(n)); if (!(p)) goto nomem; } while (0)

int ms_model_alloc(ms_model *m)
{
    size_t nz = (size_t)m->nz, ng = nz * (size_t)m->ngp, nd = (size_t)m->nn * (size_t)m->dim;
    ALLOC(m->zmat, nz);
    ALLOC(m->K, nz); ALLOC(m->G, nz); ALLOC(m->coh, nz);
    ALLOC(m->pp, nz); ALLOC(m->temp, nz); ALLOC(m->sh, nz); ALLOC(m->si, nz);
    ALLOC(m->pp_t, nz); ALLOC(m->temp_t, nz); ALLOC(m->pp0, nz); ALLOC(m->temp0, nz);
    ALLOC(m->poro, nz); ALLOC(m->ev_last, nz); ALLOC(m->pp_last, nz);
    ALLOC(m->sig, 6 * ng); ALLOC(m->eps, 6 * ng); ALLOC(m->epsp, 6 * ng);
    ALLOC(m->epeq, ng); ALLOC(m->flags, ng);
    ALLOC(m->u, nd); ALLOC(m->u_presc, nd);
    for (size_t i = 0; i < nd; i++) m->u_presc[i] = NAN;
    return CM_OK;
nomem:
    CM_FAIL(CM_ERR_NOMEM, "mechsim: out of memory for %d zones", m->nz);
}

int ms_zone_coords(const ms_model *m, int z, double *xe)
{
    const int *cn = cm_mesh_cell_nodes(m->mesh) + (size_t)z * (size_t)m->npz;
    const double *x = cm_mesh_nodes(m->mesh);
    for (int a = 0; a < m->npz; a++)
        for (int d = 0; d < 3; d++) xe[3 * a + d] = x[3 * cn[a] + d];
    return CM_OK;
}

int ms_model_update_props(ms_model *m)
{
    for (int z = 0; z < m->nz; z++) {
        const ms_material *mt = &m->mat[m->zmat[z]];
        ms_mat_moduli e;
        int rc = ms_mat_moduli_at(mt, m->sh[z], m->si[z], &e);
        m->K[z] = e.bulk_pa;
        m->G[z] = e.shear_pa;
        m->coh[z] = e.cohesion_pa;
        if (rc != CM_OK) {
            cm_error_prefix("zone %d (material %s)", z, mt->label);
            return rc;
        }
    }
    return CM_OK;
}

static int check_finite(const double *v, int n, const char *what)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i])) CM_FAIL(CM_ERR_INPUT, "%s of zone %d is not finite (%g)", what, i, v[i]);
    return CM_OK;
}

int ms_model_set_pore_pressure(ms_model *m, const double *p)
{
    CM_TRY(check_finite(p, m->nz, "pore pressure"));
    memcpy(m->pp_t, p, sizeof(double) * (size_t)m->nz);
    return CM_OK;
}

int ms_model_set_temperature(ms_model *m, const double *t)
{
    CM_TRY(check_finite(t, m->nz, "temperature"));
    for (int z = 0; z < m->nz; z++)
        if (!(t[z] > 0)) CM_FAIL(CM_ERR_INPUT, "temperature of zone %d is %g K (must be > 0)", z, t[z]);
    memcpy(m->temp_t, t, sizeof(double) * (size_t)m->nz);
    return CM_OK;
}

int ms_model_set_saturation(ms_model *m, const double *sh, const double *si)
{
    for (int z = 0; z < m->nz; z++) {
        double h = sh ? sh[z] : m->sh[z], i = si ? si[z] : m->si[z];
        if (!(h >= 0 && h <= 1) || !(i >= 0 && i <= 1) || !(h + i <= 1 + 1e-12))
            CM_FAIL(CM_ERR_INPUT, "zone %d: hydrate/ice saturation %g/%g outside [0, 1]", z, h, i);
    }
    if (sh) memcpy(m->sh, sh, sizeof(double) * (size_t)m->nz);
    if (si) memcpy(m->si, si, sizeof(double) * (size_t)m->nz);
    return ms_model_update_props(m);
}

int ms_model_prescribe(ms_model *m, int node, int comp, double v)
{
    if (node < 0 || node >= m->nn || comp < 0 || comp >= m->dim || !isfinite(v))
        CM_FAIL(CM_ERR_INPUT, "prescribe: node %d component %d value %g out of range", node, comp, v);
    m->u_presc[(size_t)node * m->dim + comp] = v;
    return CM_OK;
}

void ms_model_reset_displacement(ms_model *m)
{
    memset(m->u, 0, sizeof(double) * (size_t)m->nn * (size_t)m->dim);
    memset(m->eps, 0, sizeof(double) * 6 * (size_t)m->nz * (size_t)m->ngp);
    memset(m->ev_last, 0, sizeof(double) * (size_t)m->nz);
}

const cm_mesh *ms_model_mesh(const ms_model *m) { return m->mesh; }
int ms_model_dim(const ms_model *m) { return m->dim; }
int ms_model_n_zones(const ms_model *m) { return m->nz; }
int ms_model_n_nodes(const ms_model *m) { return m->nn; }
const double *ms_model_displacement(const ms_model *m) { return m->u; }
const char *ms_model_scene(const ms_model *m) { return m->scene; }
double ms_model_last_ratio(const ms_model *m) { return m->last_ratio; }
double ms_model_zone_bulk(const ms_model *m, int z) { return m->K[z]; }
double ms_model_zone_shear(const ms_model *m, int z) { return m->G[z]; }
double ms_model_zone_cohesion(const ms_model *m, int z) { return m->coh[z]; }
double ms_model_zone_pore_pressure(const ms_model *m, int z) { return m->pp[z]; }
double ms_model_zone_temperature(const ms_model *m, int z) { return m->temp[z]; }
double ms_model_zone_porosity(const ms_model *m, int z) { return m->poro[z]; }
long ms_model_n_solves(const ms_model *m) { return m->n_solves; }
long ms_model_n_newton(const ms_model *m) { return m->n_newton; }
int ms_model_resets_displacement(const ms_model *m) { return m->reset_displacement; }


/* The average of zone z's Gauss point values gpv (6 each) with its weights w (sum vol). */
static void zone_avg_w(const ms_model *m, int z, const double *w, double vol, const double *gpv, double out[6])
{
    for (int k = 0; k < 6; k++) out[k] = 0.0;
    for (int ip = 0; ip < m->ngp; ip++)
        for (int k = 0; k < 6; k++) out[k] += w[ip] * gpv[6 * ((size_t)z * m->ngp + ip) + k];
    for (int k = 0; k < 6; k++) out[k] /= vol;
}

/* ... with the weights the mesh was built with (build_weights) */
static void zone_avg(const ms_model *m, int z, const double *gpv, double out[6])
{
    zone_avg_w(m, z, m->zone_w + (size_t)z * m->ngp, m->zone_vol[z], gpv, out);
}

void ms_model_zone_stress(const ms_model *m, int z, int effective, double s[6])
{
    zone_avg(m, z, m->sig, s);
    if (!effective) {
        double b = m->mat[m->zmat[z]].biot;
        for (int k = 0; k < 3; k++) s[k] -= b * m->pp[z];
    }
}

void ms_model_zone_strain(const ms_model *m, int z, double e[6]) { zone_avg(m, z, m->eps, e); }

void ms_model_zone_strain_stress(const ms_model *m, int z, double e[6], double s_eff[6])
{
    zone_avg(m, z, m->eps, e);
    zone_avg(m, z, m->sig, s_eff);
}

int ms_model_zone_flags(const ms_model *m, int z)
{
    int f = 0;
    for (int ip = 0; ip < m->ngp; ip++) f |= m->flags[(size_t)z * m->ngp + ip];
    return f;
}

int ms_model_linear_solver(const ms_model *m) { return m->linear_solver; }
