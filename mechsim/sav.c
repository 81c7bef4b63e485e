/* sav.c - the mechsim SAV file (see sav.h). Plain HDF5 calls: the SAV is mechsim's own
 * format, so it does not go through the exchange schema. */
#include "mechsim/sav.h"
#include "mechsim/ms_internal.h"
#include "common/fsutil.h"
#include "common/sparse.h"
#include "common/status.h"
#include "common/version.h"
#include "exchange/h5image.h"
#include "exchange/header.h"
#include "mechsim/history.h"
#include "mechsim/mat_mohr_coulomb.h"

#include <hdf5.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct { const char *file; int err; } h5ctx;

static void h5_quiet(void) { H5Eset_auto2(H5E_DEFAULT, NULL, NULL); }

/* ---- writing -------------------------------------------------------------------- */

static void w_attr_d(h5ctx *c, hid_t o, const char *name, double v)
{
    if (c->err) return;
    hid_t s = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(o, name, H5T_IEEE_F64LE, s, H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0 || H5Awrite(a, H5T_NATIVE_DOUBLE, &v) < 0) c->err = 1;
    if (a >= 0) H5Aclose(a);
    H5Sclose(s);
}

static void w_attr_i(h5ctx *c, hid_t o, const char *name, long long v)
{
    if (c->err) return;
    hid_t s = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(o, name, H5T_STD_I64LE, s, H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0 || H5Awrite(a, H5T_NATIVE_LLONG, &v) < 0) c->err = 1;
    if (a >= 0) H5Aclose(a);
    H5Sclose(s);
}

static void w_attr_iv(h5ctx *c, hid_t o, const char *name, const int *v, int n)
{
    if (c->err) return;
    hsize_t d = (hsize_t)n;
    hid_t s = H5Screate_simple(1, &d, NULL);
    hid_t a = H5Acreate2(o, name, H5T_STD_I32LE, s, H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0 || H5Awrite(a, H5T_NATIVE_INT, v) < 0) c->err = 1;
    if (a >= 0) H5Aclose(a);
    H5Sclose(s);
}

static void w_attr_s(h5ctx *c, hid_t o, const char *name, const char *v)
{
    if (c->err) return;
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, strlen(v) + 1);
    H5Tset_strpad(t, H5T_STR_NULLTERM);
    hid_t s = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(o, name, t, s, H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0 || H5Awrite(a, t, v) < 0) c->err = 1;
    if (a >= 0) H5Aclose(a);
    H5Sclose(s);
    H5Tclose(t);
}

static void w_dset(h5ctx *c, hid_t g, const char *name, const void *data, hsize_t rows, hsize_t cols, int is_int)
{
    if (c->err) return;
    hsize_t d[2] = {rows, cols};
    hid_t s = H5Screate_simple(cols > 1 ? 2 : 1, d, NULL);
    hid_t ds = H5Dcreate2(g, name, is_int ? H5T_STD_I32LE : H5T_IEEE_F64LE, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (ds < 0 || (rows * cols > 0 && H5Dwrite(ds, is_int ? H5T_NATIVE_INT : H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL,
                                               H5P_DEFAULT, data) < 0))
        c->err = 1;
    if (ds >= 0) H5Dclose(ds);
    H5Sclose(s);
}

static hid_t w_group(h5ctx *c, hid_t o, const char *name)
{
    if (c->err) return H5I_INVALID_HID;
    hid_t g = H5Gcreate2(o, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (g < 0) c->err = 1;
    return g;
}

static void g_close(hid_t g) { if (g >= 0) H5Gclose(g); }

/* Scalar members of materials and boundaries, by name and offset (one table for both
 * directions keeps writer and reader in step). */
typedef struct { const char *name; size_t off; int is_int; } member;
#define MD(f) {#f, offsetof(ms_material, f), 0}
#define MI(f) {#f, offsetof(ms_material, f), 1}
static const member MAT_MEMBERS[] = {
    MI(model), MD(bulk_pa), MD(shear_pa), MD(cohesion_pa), MD(dbulk_pa), MD(dshear_pa),
    MD(dcohesion_pa), MD(ice_weight), MD(friction_deg), MD(dilation_deg), MD(tension_pa),
    MD(density_kg_m3), MD(thermal_expansion_per_k), MD(biot), MI(poro_model), MD(porosity),
    MD(grain_bulk_pa), MD(emp_a_per_pa), MD(emp_residual), MD(perm_c), MI(has_region),
    MD(region[0]), MD(region[1]), MD(region[2]), MD(region[3]), MD(region[4]), MD(region[5])};
#undef MD
#undef MI
#define BD(f) {#f, offsetof(ms_bc, f), 0}
#define BI(f) {#f, offsetof(ms_bc, f), 1}
static const member BC_MEMBERS[] = {BI(face), BI(type), BD(disp_m[0]), BD(disp_m[1]), BD(disp_m[2]),
                                    BD(pressure_pa), BD(force_n), BI(use_force), BD(open_zmin_m),
                                    BD(open_zmax_m), BD(well_zref_m), BD(well_rho_kg_m3),
                                    BI(well_pore)};
#undef BD
#undef BI
#define NMEM(t) ((int)(sizeof(t) / sizeof((t)[0])))

/* HDF5 attribute names cannot hold '[' ']' nicely in tools: map region[0] -> region_0. */
static void attr_name(const char *in, char *out, size_t n)
{
    size_t j = 0;
    for (size_t i = 0; in[i] && j + 1 < n; i++) {
        if (in[i] == '[') out[j++] = '_';
        else if (in[i] != ']') out[j++] = in[i];
    }
    out[j] = 0;
}

static void w_members(h5ctx *c, hid_t g, const void *obj, const member *mm, int n)
{
    for (int i = 0; i < n; i++) {
        char an[64];
        attr_name(mm[i].name, an, sizeof an);
        const char *p = (const char *)obj + mm[i].off;
        if (mm[i].is_int) w_attr_i(c, g, an, *(const int *)p);
        else w_attr_d(c, g, an, *(const double *)p);
    }
}

/* Scalar members of the model itself. */
#define CD(f) {#f, offsetof(ms_model, f), 0}
#define CI(f) {#f, offsetof(ms_model, f), 1}
static const member CTRL_MEMBERS[] = {
    CD(ratio_target), CI(ratio_kind), CI(max_newton), CI(substeps), CI(max_cuts), CI(plasticity),
    CD(gravity_m_s2), CD(temperature_ref_k), CD(max_disp_m), CI(linear_solver),
    CI(reset_displacement), CI(layer_mat), CD(well_zmin_m), CD(well_zmax_m)};
static const member COUNT_MEMBERS[] = {CD(last_ratio), CI(last_status), CI(iteration), CD(time_s), CD(dt_s)};
#undef CD
#undef CI

/* ---- validation ----------------------------------------------------------------- */

/* Everything a model holds is checked against the model it describes, in one place
 * (sav_check), by the reader before a restored model is used and by the writer before a
 * SAV is written: an index or enum in range for this model (zones, nodes, materials,
 * faces, ratio kinds, history kinds), every float finite (the documented +inf of
 * tension_pa and grain_bulk_pa aside) and inside the bounds the scene reader
 * (scene_mech.c) and the material laws (mat_hydrate.h, mat_poro.h) impose. A restored
 * value out of range is CM_ERR_INPUT (exit 2) naming the file, the object and what was
 * expected; the same on writing is CM_ERR_NUMERIC (exit 1) and nothing is written. */

typedef struct { double lo, hi; int lo_open, hi_open; } vrange;
static const vrange V_ANY = {-HUGE_VAL, HUGE_VAL, 0, 0};
static const vrange V_POS = {0.0, HUGE_VAL, 1, 0};
static const vrange V_NONNEG = {0.0, HUGE_VAL, 0, 0};
static const vrange V_UNIT = {0.0, 1.0, 0, 0};
static const vrange V_UNIT_OPEN = {0.0, 1.0, 1, 1};
static const vrange V_UNIT_LT1 = {0.0, 1.0, 0, 1};

typedef struct {
    const char *file;
    const char *how;   /* "" reading, "refusing to write: " writing */
    int code;
} vctx;

static int v_ok(double x, const vrange *r)
{
    if (!isfinite(x)) return 0;
    if (r->lo_open ? !(x > r->lo) : !(x >= r->lo)) return 0;
    if (r->hi_open ? !(x < r->hi) : !(x <= r->hi)) return 0;
    return 1;
}

static void v_expect(const vrange *r, char *b, size_t n)
{
    int lo = isfinite(r->lo), hi = isfinite(r->hi);
    if (!lo && !hi) snprintf(b, n, "a finite number");
    else if (!hi) snprintf(b, n, "a finite number %s %g", r->lo_open ? ">" : ">=", r->lo);
    else if (!lo) snprintf(b, n, "a finite number %s %g", r->hi_open ? "<" : "<=", r->hi);
    else snprintf(b, n, "a number in %c%g, %g%c", r->lo_open ? '(' : '[', r->lo, r->hi, r->hi_open ? ')' : ']');
}

static int v_fail(const vctx *v, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int v_fail(const vctx *v, const char *fmt, ...)
{
    char msg[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return cm_error_set_at(__FILE__, __LINE__, v->code, "%s: %s%s", v->file, v->how, msg);
}

/* A scalar attribute; inf_ok: +inf is a documented value (no limit). */
static int v_num(const vctx *v, const char *obj, const char *name, double x, const vrange *r, int inf_ok)
{
    if (v_ok(x, r) || (inf_ok && x == HUGE_VAL)) return CM_OK;
    char e[96];
    v_expect(r, e, sizeof e);
    return v_fail(v, "%s attribute %s = %g, expected %s%s", obj, name, x, e, inf_ok ? " or inf" : "");
}

static int v_int(const vctx *v, const char *obj, const char *name, long long x, long long lo, long long hi)
{
    if (x >= lo && x <= hi) return CM_OK;
    return v_fail(v, "%s attribute %s = %lld, expected an integer in %lld..%lld", obj, name, x, lo, hi);
}

/* n rows of ncomp values each. */
static int v_arr(const vctx *v, const char *ds, const double *a, size_t n, int ncomp, const vrange *r)
{
    for (size_t i = 0; i < n * (size_t)ncomp; i++)
        if (!v_ok(a[i], r)) {
            char e[96];
            v_expect(r, e, sizeof e);
            if (ncomp > 1) return v_fail(v, "%s[%zu][%zu] = %g, expected %s", ds, i / (size_t)ncomp, i % (size_t)ncomp, a[i], e);
            return v_fail(v, "%s[%zu] = %g, expected %s", ds, i, a[i], e);
        }
    return CM_OK;
}

/* The mesh description, before the mesh is built from it (cm_mesh_create checks that the
 * edges increase, rz's r >= 0 and ny = 1, the cell count). */
static int v_mesh_input(const vctx *v, int geom, const int n[3], int bbar, double *const edges[3])
{
    static const char *const en[3] = {"edges_x", "edges_y", "edges_z"};
    CM_TRY(v_int(v, "/mesh", "geometry", geom, CM_GEOM_CARTESIAN, CM_GEOM_RZ));
    CM_TRY(v_int(v, "/mesh", "bbar", bbar, 0, 1));
    for (int a = 0; a < 3; a++) {
        char ds[32];
        snprintf(ds, sizeof ds, "/mesh/%s", en[a]);
        CM_TRY(v_arr(v, ds, edges[a], (size_t)n[a] + 1, 1, &V_ANY));
    }
    return CM_OK;
}

static int v_material(const vctx *v, const ms_model *m, int i)
{
    const ms_material *mt = &m->mat[i];
    char o[32];
    snprintf(o, sizeof o, "/materials/%03d", i);
    if (!ms_mat_find_id(ms_mat_builtin(), mt->model) || (mt->ops && mt->ops->sav_id != mt->model))
        return v_fail(v, "%s attribute model = %d, expected the number of a built-in constitutive model "
                      "(mat_ops.h: %d elastic, %d mohr-coulomb)", o, mt->model, MS_MAT_ELASTIC, MS_MAT_MC);
    CM_TRY(v_num(v, o, "bulk_pa", mt->bulk_pa, &V_POS, 0));
    CM_TRY(v_num(v, o, "shear_pa", mt->shear_pa, &V_POS, 0));
    CM_TRY(v_num(v, o, "cohesion_pa", mt->cohesion_pa, &V_NONNEG, 0));
    CM_TRY(v_num(v, o, "dbulk_pa", mt->dbulk_pa, &V_ANY, 0));
    CM_TRY(v_num(v, o, "dshear_pa", mt->dshear_pa, &V_ANY, 0));
    CM_TRY(v_num(v, o, "dcohesion_pa", mt->dcohesion_pa, &V_ANY, 0));
    CM_TRY(v_num(v, o, "ice_weight", mt->ice_weight, &V_NONNEG, 0));
    const vrange fr = {0.0, 89.0, 0, 0}, dil = {0.0, mt->friction_deg, 0, 0};
    CM_TRY(v_num(v, o, "friction_deg", mt->friction_deg, &fr, 0));
    CM_TRY(v_num(v, o, "dilation_deg", mt->dilation_deg, &dil, 0));
    CM_TRY(v_num(v, o, "tension_pa", mt->tension_pa, &V_NONNEG, 1));
    CM_TRY(v_num(v, o, "density_kg_m3", mt->density_kg_m3, m->gravity_m_s2 > 0 ? &V_POS : &V_NONNEG, 0));
    CM_TRY(v_num(v, o, "thermal_expansion_per_k", mt->thermal_expansion_per_k, &V_ANY, 0));
    CM_TRY(v_num(v, o, "biot", mt->biot, &V_UNIT, 0));
    CM_TRY(v_int(v, o, "poro_model", mt->poro_model, MS_PORO_NONE, MS_PORO_EULERIAN));
    CM_TRY(v_num(v, o, "porosity", mt->porosity, mt->poro_model != MS_PORO_NONE ? &V_UNIT_OPEN : &V_UNIT_LT1, 0));
    CM_TRY(v_num(v, o, "grain_bulk_pa", mt->grain_bulk_pa, &V_POS, 1));
    CM_TRY(v_num(v, o, "emp_a_per_pa", mt->emp_a_per_pa, &V_NONNEG, 0));
    const vrange res = {0.0, mt->poro_model == MS_PORO_EMPIRICAL ? mt->porosity : 1.0, 0, 1};
    CM_TRY(v_num(v, o, "emp_residual", mt->emp_residual, &res, 0));
    CM_TRY(v_num(v, o, "perm_c", mt->perm_c, &V_ANY, 0));
    CM_TRY(v_int(v, o, "has_region", mt->has_region, 0, 1));
    for (int k = 0; k < 6; k++) {
        char an[24];
        snprintf(an, sizeof an, "region_%d", k);
        CM_TRY(v_num(v, o, an, mt->region[k], &V_ANY, 0));
    }
    for (int k = 0; mt->ops && k < mt->ops->n_par; k++) {
        char an[80];
        snprintf(an, sizeof an, "par_%s", mt->ops->par_names[k]);
        CM_TRY(v_num(v, o, an, mt->par[k], &V_ANY, 0));
    }
    ms_mat_moduli e;
    if (ms_mat_moduli_at(mt, 0.0, 0.0, &e) != CM_OK) {
        char why[512];
        snprintf(why, sizeof why, "%s", cm_error_msg());
        return v_fail(v, "%s: %s", o, why);
    }
    return CM_OK;
}

static int v_boundary(const vctx *v, const ms_model *m, int i)
{
    const ms_bc *b = &m->bc[i];
    char o[32];
    snprintf(o, sizeof o, "/boundaries/%03d", i);
    CM_TRY(v_int(v, o, "face", b->face, CM_FACE_XMIN, CM_FACE_ZMAX));
    if (m->dim == 2 && (b->face == CM_FACE_YMIN || b->face == CM_FACE_YMAX))
        return v_fail(v, "%s attribute face = %d, expected 0, 1, 4 or 5 (a 2-D model has no y faces)", o, b->face);
    CM_TRY(v_int(v, o, "type", b->type, MS_BC_FIXED, MS_BC_WELLBORE));
    for (int a = 0; a < 3; a++) {
        char an[24];
        snprintf(an, sizeof an, "disp_m_%d", a);
        CM_TRY(v_num(v, o, an, b->disp_m[a], &V_ANY, 0));
    }
    CM_TRY(v_num(v, o, "pressure_pa", b->pressure_pa, &V_ANY, 0));
    CM_TRY(v_num(v, o, "force_n", b->force_n, &V_ANY, 0));
    CM_TRY(v_int(v, o, "use_force", b->use_force, 0, 1));
    CM_TRY(v_num(v, o, "open_zmin_m", b->open_zmin_m, &V_ANY, 0));
    CM_TRY(v_num(v, o, "open_zmax_m", b->open_zmax_m, &V_ANY, 0));
    CM_TRY(v_num(v, o, "well_zref_m", b->well_zref_m, &V_ANY, 0));
    CM_TRY(v_num(v, o, "well_rho_kg_m3", b->well_rho_kg_m3, &V_ANY, 0));
    CM_TRY(v_int(v, o, "well_pore", b->well_pore, 0, MS_WELL_SCREEN));
    if (b->type == MS_BC_WELLBORE && (m->geom != CM_GEOM_RZ || b->face != CM_FACE_XMIN ||
                                      !(b->open_zmin_m < b->open_zmax_m) || b->well_rho_kg_m3 < 0))
        return v_fail(v, "%s attribute type = 4 (a well bore) on face %d, open %g..%g m, %g kg/m3: expected the xmin "
                      "face of an r-z model, open_zmin_m < open_zmax_m, well_rho_kg_m3 >= 0", o, b->face,
                      b->open_zmin_m, b->open_zmax_m, b->well_rho_kg_m3);
    for (int j = 0; j < i && b->type == MS_BC_PLATEN; j++)
        if (m->bc[j].type == MS_BC_PLATEN && m->bc[j].face == b->face)
            return v_fail(v, "%s: a second platen on face %d (the first: /boundaries/%03d)", o, b->face, j);
    return CM_OK;
}

static int v_history(const vctx *v, const ms_model *m, int i)
{
    const ms_history *h = &m->hist[i];
    char o[32], ds[48];
    snprintf(o, sizeof o, "/history/%03d", i);
    int where, comp;
    if (!h->name[0]) return v_fail(v, "%s attribute name is empty, expected a history name", o);
    for (int j = 0; j < i; j++)
        if (!strcmp(m->hist[j].name, h->name))
            return v_fail(v, "%s attribute name '%s' is also /history/%03d's, expected one history per name", o, h->name, j);
    if (ms_history_kind(h->kind, &where, &comp) != 0)
        return v_fail(v, "%s attribute kind = %d, expected a history quantity (mechsim/batch.h)", o, h->kind);
    if (where == MS_HIST_GLOBAL && h->index != 0)
        return v_fail(v, "%s attribute index = %d, expected 0 (a global quantity)", o, h->index);
    if (where == MS_HIST_NODE && (h->index < 0 || h->index >= m->nn))
        return v_fail(v, "%s attribute index = %d, expected a node index in 0..%d (the model has %d nodes)", o,
                      h->index, m->nn - 1, m->nn);
    if (where == MS_HIST_ZONE && (h->index < 0 || h->index >= m->nz))
        return v_fail(v, "%s attribute index = %d, expected a zone index in 0..%d (the model has %d zones)", o,
                      h->index, m->nz - 1, m->nz);
    if (h->comp != comp) return v_fail(v, "%s attribute comp = %d, expected %d (the quantity's component)", o, h->comp, comp);
    /* one value per successful solve since the history was added */
    if (h->n < 0 || h->n > m->n_solves)
        return v_fail(v, "%s/values: %d values, expected at most one per solve (%ld solves)", o, h->n, m->n_solves);
    snprintf(ds, sizeof ds, "%s/values", o);
    return v_arr(v, ds, h->v, (size_t)h->n, 1, &V_ANY);
}

static int sav_check(const ms_model *m, const vctx *v)
{
    if (m->general) CM_TRY(v_int(v, "/mesh", "bbar", m->ek.bbar, 0, 1));
    else CM_TRY(v_mesh_input(v, m->geom, m->n, m->ek.bbar, (double *const *)m->edges));
    const double *vol = cm_mesh_volumes(m->mesh);
    for (int z = 0; z < m->nz; z++)   /* finite edges can still give an overflowing volume */
        if (!(vol[z] > 0 && isfinite(vol[z])))
            return v_fail(v, "/mesh: zone %d has volume %g m3, expected a finite positive volume", z, vol[z]);
    const char *c = "/control";
    CM_TRY(v_num(v, c, "ratio_target", m->ratio_target, &V_UNIT_OPEN, 0));
    CM_TRY(v_int(v, c, "ratio_kind", m->ratio_kind, MS_RATIO_LOCAL, MS_RATIO_MAX));
    CM_TRY(v_int(v, c, "max_newton", m->max_newton, 1, 1000));         /* scene_mech.c's ranges */
    CM_TRY(v_int(v, c, "substeps", m->substeps, 1, 100000));
    CM_TRY(v_int(v, c, "max_cuts", m->max_cuts, 0, 40));
    CM_TRY(v_int(v, c, "plasticity", m->plasticity, 0, 1));
    CM_TRY(v_num(v, c, "gravity_m_s2", m->gravity_m_s2, &V_NONNEG, 0));
    CM_TRY(v_num(v, c, "temperature_ref_k", m->temperature_ref_k, &V_POS, 0));
    CM_TRY(v_num(v, c, "max_disp_m", m->max_disp_m, &V_POS, 0));
    if (m->linear_solver != CM_LS_KLU && m->linear_solver != CM_LS_UMFPACK && m->linear_solver != CM_LS_SAAMG)
        return v_fail(v, "%s attribute linear_solver = %d, expected %d (KLU), %d (UMFPACK) or %d (AMG)", c,
                      m->linear_solver, CM_LS_KLU, CM_LS_UMFPACK, CM_LS_SAAMG);
    CM_TRY(v_int(v, c, "reset_displacement", m->reset_displacement, 0, 1));
    for (int i = 0; i < m->n_mat; i++) CM_TRY(v_material(v, m, i));
    for (int i = 0; i < m->n_bc; i++) CM_TRY(v_boundary(v, m, i));

    size_t nz = (size_t)m->nz, ng = nz * (size_t)m->ngp, nd = (size_t)m->nn * (size_t)m->dim;
    for (size_t z = 0; z < nz; z++)
        if (m->zmat[z] < 0 || m->zmat[z] >= m->n_mat)
            return v_fail(v, "/zone/material[%zu] = %d, expected a material index in 0..%d", z, m->zmat[z], m->n_mat - 1);
    CM_TRY(v_arr(v, "/zone/bulk_modulus", m->K, nz, 1, &V_POS));
    CM_TRY(v_arr(v, "/zone/shear_modulus", m->G, nz, 1, &V_POS));
    CM_TRY(v_arr(v, "/zone/cohesion", m->coh, nz, 1, &V_NONNEG));
    CM_TRY(v_arr(v, "/zone/pore_pressure", m->pp, nz, 1, &V_ANY));
    CM_TRY(v_arr(v, "/zone/temperature", m->temp, nz, 1, &V_POS));
    CM_TRY(v_arr(v, "/zone/sat_hydrate", m->sh, nz, 1, &V_UNIT));
    CM_TRY(v_arr(v, "/zone/sat_ice", m->si, nz, 1, &V_UNIT));
    for (size_t z = 0; z < nz; z++)     /* the tolerance of ms_model_set_saturation() */
        if (!(m->sh[z] + m->si[z] <= 1 + 1e-12))
            return v_fail(v, "/zone/sat_hydrate[%zu] + /zone/sat_ice[%zu] = %g, expected <= 1", z, z, m->sh[z] + m->si[z]);
    CM_TRY(v_arr(v, "/zone/pore_pressure_target", m->pp_t, nz, 1, &V_ANY));
    CM_TRY(v_arr(v, "/zone/temperature_target", m->temp_t, nz, 1, &V_POS));
    CM_TRY(v_arr(v, "/zone/pore_pressure_ref", m->pp0, nz, 1, &V_ANY));
    CM_TRY(v_arr(v, "/zone/temperature_ref", m->temp0, nz, 1, &V_POS));
    for (size_t z = 0; z < nz; z++) {   /* (0, 1) where the material has a porosity (mat_poro.h) */
        const vrange *r = m->mat[m->zmat[z]].porosity > 0 ? &V_UNIT_OPEN : &V_UNIT_LT1;
        char e[96];
        if (!v_ok(m->poro[z], r)) {
            v_expect(r, e, sizeof e);
            return v_fail(v, "/zone/porosity[%zu] = %g, expected %s", z, m->poro[z], e);
        }
    }
    CM_TRY(v_arr(v, "/zone/vol_strain_last", m->ev_last, nz, 1, &V_ANY));
    CM_TRY(v_arr(v, "/zone/pore_pressure_last", m->pp_last, nz, 1, &V_ANY));
    CM_TRY(v_arr(v, "/gp/stress_effective", m->sig, ng, 6, &V_ANY));
    CM_TRY(v_arr(v, "/gp/strain", m->eps, ng, 6, &V_ANY));
    CM_TRY(v_arr(v, "/gp/plastic_strain", m->epsp, ng, 6, &V_ANY));
    CM_TRY(v_arr(v, "/gp/plastic_eq", m->epeq, ng, 1, &V_NONNEG));
    const int fl = MS_MC_SHEAR_NOW | MS_MC_TENSION_NOW | MS_MC_SHEAR_PAST | MS_MC_TENSION_PAST;
    for (size_t g = 0; g < ng; g++)
        if (m->flags[g] & ~fl)
            return v_fail(v, "/gp/flags[%zu] = %d, expected Mohr-Coulomb state bits (0..%d)", g, m->flags[g], fl);
    CM_TRY(v_arr(v, "/node/displacement", m->u, nd / (size_t)m->dim, m->dim, &V_ANY));
    for (size_t d = 0; d < nd; d++)   /* NaN marks a free component */
        if (!isnan(m->u_presc[d]) && !isfinite(m->u_presc[d]))
            return v_fail(v, "/node/prescribed_value[%zu][%zu] = %g, expected a finite number", d / (size_t)m->dim,
                          d % (size_t)m->dim, m->u_presc[d]);

    c = "/counters";
    CM_TRY(v_num(v, c, "last_ratio", m->last_ratio, &V_NONNEG, 0));
    if (m->last_status != CM_OK && m->last_status != CM_NOT_CONVERGED && m->last_status != CM_OUT_OF_RANGE &&
        !(m->last_status >= CM_ERR_NUMERIC && m->last_status <= CM_ERR_INPUT))
        return v_fail(v, "%s attribute last_status = %d, expected a status code (common/status.h)", c, m->last_status);
    CM_TRY(v_int(v, c, "iteration", m->iteration, 0, INT_MAX));
    CM_TRY(v_num(v, c, "time_s", m->time_s, &V_ANY, 0));
    CM_TRY(v_num(v, c, "dt_s", m->dt_s, &V_NONNEG, 0));
    CM_TRY(v_int(v, c, "n_solves", m->n_solves, 0, LONG_MAX));
    CM_TRY(v_int(v, c, "n_newton", m->n_newton, 0, LONG_MAX));
    CM_TRY(v_int(v, c, "n_substeps", m->n_substeps_done, 0, LONG_MAX));
    CM_TRY(v_int(v, c, "n_cuts", m->n_cuts, 0, LONG_MAX));
    CM_TRY(v_int(v, c, "step", m->step, 0, LLONG_MAX));
    if (!ex_scheme_valid(m->scheme))
        return v_fail(v, "%s attribute scheme = '%s', expected time-step, iterative, jacobian or none", c, m->scheme);
    for (int i = 0; i < m->n_hist; i++) CM_TRY(v_history(v, m, i));
    return CM_OK;
}

int ms_sav_write(const ms_model *m, const char *path, const cm_io *io)
{
    /* a model that its own reader would refuse is never written (nor its temporary) */
    vctx v = {path, "refusing to write: the model's ", CM_ERR_NUMERIC};
    CM_TRY(sav_check(m, &v));
    h5_quiet();
    char tmp[4200];
    CM_TRY(cm_atomic_tmpname(path, tmp, sizeof tmp));
    h5ctx c = {path, 0};
    /* built in memory and written whole (exchange/h5image.h) */
    hid_t f = ex_h5image_create(tmp);
    if (f < 0) CM_FAIL(CM_ERR_IO, "%s: cannot create the SAV file in memory", path);
    char ver[256];
    int fv[2] = {MS_SAV_MAJOR, MS_SAV_MINOR};
    w_attr_s(&c, f, "format", MS_SAV_FORMAT);
    w_attr_iv(&c, f, "format_version", fv, 2);
    snprintf(ver, sizeof ver, "mechsim %s", HBSIM_VERSION);
    w_attr_s(&c, f, "producer", ver);
    w_attr_s(&c, f, "scene", m->scene);
    w_attr_s(&c, f, "stress_sign", "tension_positive");

    hid_t g = w_group(&c, f, "mesh");
    if (m->general) {
        /* a general mesh (1.2): geometry 2, n = {zones, nodes, 8}, its nodes, hexahedra,
         * volumes and centres as they are (ms_internal.h) */
        int gn[3] = {m->nz, m->nn, 8};
        w_attr_i(&c, g, "geometry", MS_SAV_GEOM_GENERAL);
        w_attr_iv(&c, g, "n", gn, 3);
        w_attr_i(&c, g, "bbar", m->ek.bbar);
        w_dset(&c, g, "nodes", cm_mesh_nodes(m->mesh), (hsize_t)m->nn, 3, 0);
        w_dset(&c, g, "cells", cm_mesh_cell_nodes(m->mesh), (hsize_t)m->nz, 8, 1);
        w_dset(&c, g, "volumes", cm_mesh_volumes(m->mesh), (hsize_t)m->nz, 1, 0);
        w_dset(&c, g, "centers", cm_mesh_centers(m->mesh), (hsize_t)m->nz, 3, 0);
    } else {
        w_attr_i(&c, g, "geometry", m->geom);
        w_attr_iv(&c, g, "n", m->n, 3);
        w_attr_i(&c, g, "bbar", m->ek.bbar);
        static const char *const en[3] = {"edges_x", "edges_y", "edges_z"};
        for (int a = 0; a < 3; a++) w_dset(&c, g, en[a], m->edges[a], (hsize_t)m->n[a] + 1, 1, 0);
    }
    g_close(g);

    g = w_group(&c, f, "control");
    w_members(&c, g, m, CTRL_MEMBERS, NMEM(CTRL_MEMBERS));
    g_close(g);

    g = w_group(&c, f, "materials");
    for (int i = 0; i < m->n_mat; i++) {
        char nm[16];
        snprintf(nm, sizeof nm, "%03d", i);
        hid_t h = w_group(&c, g, nm);
        w_attr_s(&c, h, "label", m->mat[i].label);
        w_members(&c, h, &m->mat[i], MAT_MEMBERS, NMEM(MAT_MEMBERS));
        const ms_mat_ops *ops = m->mat[i].ops;
        for (int k = 0; ops && k < ops->n_par; k++) {   /* the model's own parameters (mat_ops.h) */
            char an[80];
            snprintf(an, sizeof an, "par_%s", ops->par_names[k]);
            w_attr_d(&c, h, an, m->mat[i].par[k]);
        }
        g_close(h);
    }
    g_close(g);
    g = w_group(&c, f, "boundaries");
    for (int i = 0; i < m->n_bc; i++) {
        char nm[16];
        snprintf(nm, sizeof nm, "%03d", i);
        hid_t h = w_group(&c, g, nm);
        w_attr_s(&c, h, "label", m->bc[i].label);
        w_members(&c, h, &m->bc[i], BC_MEMBERS, NMEM(BC_MEMBERS));
        g_close(h);
    }
    g_close(g);

    hsize_t nz = (hsize_t)m->nz, ng = nz * (hsize_t)m->ngp, nn = (hsize_t)m->nn;
    g = w_group(&c, f, "zone");
    w_dset(&c, g, "material", m->zmat, nz, 1, 1);
    w_dset(&c, g, "bulk_modulus", m->K, nz, 1, 0);
    w_dset(&c, g, "shear_modulus", m->G, nz, 1, 0);
    w_dset(&c, g, "cohesion", m->coh, nz, 1, 0);
    w_dset(&c, g, "pore_pressure", m->pp, nz, 1, 0);
    w_dset(&c, g, "temperature", m->temp, nz, 1, 0);
    w_dset(&c, g, "sat_hydrate", m->sh, nz, 1, 0);
    w_dset(&c, g, "sat_ice", m->si, nz, 1, 0);
    w_dset(&c, g, "pore_pressure_target", m->pp_t, nz, 1, 0);
    w_dset(&c, g, "temperature_target", m->temp_t, nz, 1, 0);
    w_dset(&c, g, "pore_pressure_ref", m->pp0, nz, 1, 0);
    w_dset(&c, g, "temperature_ref", m->temp0, nz, 1, 0);
    w_dset(&c, g, "porosity", m->poro, nz, 1, 0);
    w_dset(&c, g, "vol_strain_last", m->ev_last, nz, 1, 0);
    w_dset(&c, g, "pore_pressure_last", m->pp_last, nz, 1, 0);
    g_close(g);
    g = w_group(&c, f, "gp");
    w_dset(&c, g, "stress_effective", m->sig, ng, 6, 0);
    w_dset(&c, g, "strain", m->eps, ng, 6, 0);
    w_dset(&c, g, "plastic_strain", m->epsp, ng, 6, 0);
    w_dset(&c, g, "plastic_eq", m->epeq, ng, 1, 0);
    w_dset(&c, g, "flags", m->flags, ng, 1, 1);
    g_close(g);
    g = w_group(&c, f, "node");
    w_dset(&c, g, "displacement", m->u, nn, (hsize_t)m->dim, 0);
    {
        size_t nd = (size_t)m->nn * m->dim;
        int *mask = malloc(sizeof(int) * (nd ? nd : 1));
        double *val = malloc(sizeof(double) * (nd ? nd : 1));
        if (!mask || !val) c.err = 2;
        else {
            for (size_t d = 0; d < nd; d++) {
                mask[d] = !isnan(m->u_presc[d]);
                val[d] = mask[d] ? m->u_presc[d] : 0.0;
            }
            w_dset(&c, g, "prescribed_mask", mask, nn, (hsize_t)m->dim, 1);
            w_dset(&c, g, "prescribed_value", val, nn, (hsize_t)m->dim, 0);
        }
        free(mask); free(val);
    }
    g_close(g);
    g = w_group(&c, f, "counters");
    w_members(&c, g, m, COUNT_MEMBERS, NMEM(COUNT_MEMBERS));
    w_attr_i(&c, g, "n_solves", m->n_solves);
    w_attr_i(&c, g, "n_newton", m->n_newton);
    w_attr_i(&c, g, "n_substeps", m->n_substeps_done);
    w_attr_i(&c, g, "n_cuts", m->n_cuts);
    w_attr_i(&c, g, "step", m->step);
    w_attr_s(&c, g, "scheme", m->scheme);
    g_close(g);
    g = w_group(&c, f, "history");
    for (int i = 0; i < m->n_hist; i++) {
        char nm[16];
        snprintf(nm, sizeof nm, "%03d", i);
        const ms_history *h = &m->hist[i];
        hid_t hh = w_group(&c, g, nm);
        w_attr_s(&c, hh, "name", h->name);
        w_attr_i(&c, hh, "kind", h->kind);
        w_attr_i(&c, hh, "index", h->index);
        w_attr_i(&c, hh, "comp", h->comp);
        w_dset(&c, hh, "values", h->v, (hsize_t)h->n, 1, 0);
        g_close(hh);
    }
    g_close(g);
    int bad = c.err;
    if (bad) {
        ex_h5image_discard(f);
        if (bad == 2) CM_FAIL(CM_ERR_NOMEM, "%s: out of memory writing the SAV", path);
        CM_FAIL(CM_ERR_IO, "%s: HDF5 write failed", path);
    }
    return ex_h5image_publish(f, path, io);
}

/* ---- reading -------------------------------------------------------------------- */

/* Attribute name of obj with exactly count elements, read as mem. */
static int r_attr(h5ctx *c, hid_t o, const char *obj, const char *name, hid_t mem, void *v, int count)
{
    if (c->err) return -1;
    if (o < 0 || H5Aexists(o, name) <= 0) {
        c->err = 1;
        return cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: %s: attribute %s is missing", c->file, obj, name);
    }
    hid_t a = H5Aopen(o, name, H5P_DEFAULT);
    hid_t s = a >= 0 ? H5Aget_space(a) : H5I_INVALID_HID;
    hssize_t np = s >= 0 ? H5Sget_simple_extent_npoints(s) : -1;
    int ok = a >= 0 && np == count && H5Aread(a, mem, v) >= 0;
    if (s >= 0) H5Sclose(s);
    if (a >= 0) H5Aclose(a);
    if (!ok) {
        c->err = 1;
        if (np >= 0 && np != count)
            return cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: %s: attribute %s has %lld values, expected %d",
                                   c->file, obj, name, (long long)np, count);
        return cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: %s: attribute %s unreadable (expected %s)", c->file,
                               obj, name, mem == H5T_NATIVE_DOUBLE ? "a number" : "an integer");
    }
    return 0;
}

static double r_d(h5ctx *c, hid_t o, const char *obj, const char *name)
{
    double v = 0.0;
    r_attr(c, o, obj, name, H5T_NATIVE_DOUBLE, &v, 1);
    return v;
}

static long long r_i(h5ctx *c, hid_t o, const char *obj, const char *name)
{
    long long v = 0;
    r_attr(c, o, obj, name, H5T_NATIVE_LLONG, &v, 1);
    return v;
}

/* An integer attribute stored into an int: a value beyond int is damage, not a wrap. */
static int r_int(h5ctx *c, hid_t o, const char *obj, const char *name)
{
    long long v = r_i(c, o, obj, name);
    if (!c->err && (v < INT_MIN || v > INT_MAX)) {
        c->err = 1;
        cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: %s attribute %s = %lld, expected a 32-bit integer",
                        c->file, obj, name, v);
        return 0;
    }
    return (int)v;
}

static void r_s(h5ctx *c, hid_t o, const char *obj, const char *name, char *buf, size_t n)
{
    buf[0] = 0;
    if (c->err) return;
    if (o < 0 || H5Aexists(o, name) <= 0) {
        c->err = 1;
        cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: %s: attribute %s is missing", c->file, obj, name);
        return;
    }
    hid_t a = H5Aopen(o, name, H5P_DEFAULT);
    hid_t t = a >= 0 ? H5Aget_type(a) : H5I_INVALID_HID;
    hid_t s = a >= 0 ? H5Aget_space(a) : H5I_INVALID_HID;
    size_t sz = t >= 0 ? H5Tget_size(t) : 0;
    int ok = a >= 0 && t >= 0 && s >= 0 && H5Sget_simple_extent_npoints(s) == 1 && H5Tget_class(t) == H5T_STRING &&
             !H5Tis_variable_str(t) && sz < n;
    if (ok) {
        hid_t mt = H5Tcopy(H5T_C_S1);
        H5Tset_size(mt, sz);
        ok = H5Aread(a, mt, buf) >= 0;
        buf[sz < n ? sz : n - 1] = 0;
        H5Tclose(mt);
    }
    if (s >= 0) H5Sclose(s);
    if (t >= 0) H5Tclose(t);
    if (a >= 0) H5Aclose(a);
    if (!ok) {
        c->err = 1;
        cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: %s: attribute %s is not a short string", c->file, obj, name);
    }
}

static void r_members(h5ctx *c, hid_t g, const char *obj, void *o, const member *mm, int n)
{
    for (int i = 0; i < n && !c->err; i++) {
        char an[64];
        attr_name(mm[i].name, an, sizeof an);
        char *p = (char *)o + mm[i].off;
        if (mm[i].is_int) *(int *)p = r_int(c, g, obj, an);
        else *(double *)p = r_d(c, g, obj, an);
    }
}

/* The shape of dataset name of g: rows (and cols, 1 for rank 1); -1 when absent or not
 * a rank 1-2 dataset. */
static int r_shape(hid_t g, const char *name, hsize_t *rows, hsize_t *cols)
{
    *rows = 0;
    *cols = 1;
    if (g < 0 || H5Lexists(g, name, H5P_DEFAULT) <= 0) return -1;
    hid_t ds = H5Dopen2(g, name, H5P_DEFAULT);
    hid_t s = ds >= 0 ? H5Dget_space(ds) : H5I_INVALID_HID;
    int rank = s >= 0 ? H5Sget_simple_extent_ndims(s) : -1;
    hsize_t d[2] = {0, 1};
    if (rank >= 1 && rank <= 2) H5Sget_simple_extent_dims(s, d, NULL);
    if (s >= 0) H5Sclose(s);
    if (ds >= 0) H5Dclose(ds);
    if (rank < 1 || rank > 2) return -1;
    *rows = d[0];
    *cols = rank == 2 ? d[1] : 1;
    return 0;
}

static void r_dset(h5ctx *c, hid_t g, const char *gname, const char *name, void *out, hsize_t rows,
                   hsize_t cols, int is_int)
{
    if (c->err) return;
    hsize_t r, k;
    if (g < 0 || H5Lexists(g, name, H5P_DEFAULT) <= 0) {
        c->err = 1;
        cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: /%s/%s is missing", c->file, gname, name);
        return;
    }
    if (r_shape(g, name, &r, &k) != 0 || r != rows || k != cols) {
        c->err = 1;
        cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: /%s/%s: expected %llu x %llu values, found %llu x %llu",
                        c->file, gname, name, (unsigned long long)rows, (unsigned long long)cols,
                        (unsigned long long)r, (unsigned long long)k);
        return;
    }
    hid_t ds = H5Dopen2(g, name, H5P_DEFAULT);
    int ok = ds >= 0;
    if (ok && rows * cols > 0)
        ok = H5Dread(ds, is_int ? H5T_NATIVE_INT : H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) >= 0;
    if (ds >= 0) H5Dclose(ds);
    if (!ok) {
        c->err = 1;
        cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: /%s/%s: unreadable (damaged, or not %s)", c->file, gname,
                        name, is_int ? "integers" : "numbers");
    }
}

static hid_t r_group(h5ctx *c, hid_t o, const char *name)
{
    if (c->err) return H5I_INVALID_HID;
    if (o < 0 || H5Lexists(o, name, H5P_DEFAULT) <= 0) {
        c->err = 1;
        cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: group %s is missing", c->file, name);
        return H5I_INVALID_HID;
    }
    hid_t g = H5Gopen2(o, name, H5P_DEFAULT);
    if (g < 0) {
        c->err = 1;
        cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: group %s unreadable", c->file, name);
    }
    return g;
}

static int count_children(hid_t g)
{
    H5G_info_t gi;
    if (g < 0 || H5Gget_info(g, &gi) < 0 || gi.nlinks > INT_MAX) return -1;
    return (int)gi.nlinks;
}

/* Every failure of reading a SAV whose file is there is bad input (exit 2): a damaged or
 * foreign file, a missing object, a value out of range for the model (sav_check). */
/* /mesh of a general mesh (geometry 2): shapes first (n must not allocate what the file does
 * not hold), then the values, checked by cm_mesh_create_general (finite nodes, positive
 * volumes, node indices in range) and the element's Jacobians at the first solve. */
static int read_general_mesh(h5ctx *c, const vctx *v, hid_t g, ms_model *m)
{
    int gn[3] = {0, 0, 0};
    r_attr(c, g, "/mesh", "n", H5T_NATIVE_INT, gn, 3);
    if (c->err) return CM_OK;
    if (gn[0] < 1 || gn[0] > 50000000 || gn[1] < 8 || gn[1] > 400000000 || gn[2] != 8)
        return v_fail(v, "/mesh: n = {%d, %d, %d}, expected {zones 1..5e7, nodes >= 8, 8}", gn[0], gn[1], gn[2]);
    static const char *const ds[4] = {"nodes", "cells", "volumes", "centers"};
    const hsize_t rows[4] = {(hsize_t)gn[1], (hsize_t)gn[0], (hsize_t)gn[0], (hsize_t)gn[0]}, cols[4] = {3, 8, 1, 3};
    for (int i = 0; i < 4; i++) {
        hsize_t r, k;
        if (r_shape(g, ds[i], &r, &k) != 0 || r != rows[i] || k != cols[i])
            return v_fail(v, "/mesh/%s: expected %llu x %llu values (n = {%d, %d, 8}), found %llu x %llu", ds[i],
                          (unsigned long long)rows[i], (unsigned long long)cols[i], gn[0], gn[1], (unsigned long long)r,
                          (unsigned long long)k);
    }
    double *x = malloc(sizeof(double) * 3 * (size_t)gn[1]), *vol = malloc(sizeof(double) * (size_t)gn[0]),
           *ctr = malloc(sizeof(double) * 3 * (size_t)gn[0]);
    int *cn = malloc(sizeof(int) * 8 * (size_t)gn[0]), rc = CM_OK;
    if (!x || !vol || !ctr || !cn) rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory");
    if (rc == CM_OK) {
        r_dset(c, g, "mesh", "nodes", x, (hsize_t)gn[1], 3, 0);
        r_dset(c, g, "mesh", "cells", cn, (hsize_t)gn[0], 8, 1);
        r_dset(c, g, "mesh", "volumes", vol, (hsize_t)gn[0], 1, 0);
        r_dset(c, g, "mesh", "centers", ctr, (hsize_t)gn[0], 3, 0);
    }
    if (rc == CM_OK && !c->err) {
        rc = ms_model_general_mesh(m, gn[1], x, gn[0], cn, vol, ctr);
        if (rc != CM_OK) {
            cm_error_prefix("%s: /mesh", v->file);
            rc = CM_ERR_INPUT;
        }
    }
    free(x); free(vol); free(ctr); free(cn);
    return rc;
}

int ms_sav_read(const char *path, ms_model **out)
{
    *out = NULL;
    h5_quiet();
    cm_error_clear();
    if (!cm_path_exists(path)) CM_FAIL(CM_ERR_IO, "%s: no such SAV file", path);
    if (access(path, R_OK) != 0) CM_FAIL(CM_ERR_IO, "%s: SAV file not readable", path);
    if (H5Fis_hdf5(path) <= 0) CM_FAIL(CM_ERR_INPUT, "%s: not an HDF5 file (a damaged or truncated SAV?)", path);
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) CM_FAIL(CM_ERR_INPUT, "%s: truncated or damaged HDF5 file", path);
    h5ctx c = {path, 0};
    vctx v = {path, "", CM_ERR_INPUT};
    char fmt[64];
    int fv[2] = {0, 0};
    r_s(&c, f, "/", "format", fmt, sizeof fmt);
    if (!c.err && strcmp(fmt, MS_SAV_FORMAT) != 0) {
        H5Fclose(f);
        CM_FAIL(CM_ERR_INPUT, "%s: format '%s' is not a mechsim SAV ('%s')", path, fmt, MS_SAV_FORMAT);
    }
    if (!c.err) r_attr(&c, f, "/", "format_version", H5T_NATIVE_INT, fv, 2);
    if (!c.err && fv[0] != MS_SAV_MAJOR) {
        H5Fclose(f);
        CM_FAIL(CM_ERR_INPUT, "%s: SAV format version %d.%d, this mechsim reads %d.x", path, fv[0], fv[1], MS_SAV_MAJOR);
    }
    if (c.err) { H5Fclose(f); return CM_ERR_INPUT; }
    ms_model *m = calloc(1, sizeof *m);
    if (!m) { H5Fclose(f); CM_FAIL(CM_ERR_NOMEM, "out of memory"); }
    int rc = CM_OK;
    r_s(&c, f, "/", "scene", m->scene, sizeof m->scene);
    hid_t g = r_group(&c, f, "mesh");
    m->geom = r_int(&c, g, "/mesh", "geometry");
    if (!c.err) r_attr(&c, g, "/mesh", "n", H5T_NATIVE_INT, m->n, 3);
    m->ek.bbar = r_int(&c, g, "/mesh", "bbar");
    if (!c.err && m->geom == MS_SAV_GEOM_GENERAL) {
        rc = read_general_mesh(&c, &v, g, m);
        g_close(g);
        if (rc != CM_OK) goto fail_rc;
        if (c.err) goto fail;
        goto mesh_done;
    }
    static const char *const en[3] = {"edges_x", "edges_y", "edges_z"};
    for (int a = 0; a < 3 && !c.err; a++) {
        if (m->n[a] < 1 || m->n[a] > 50000000) {
            c.err = 1;
            cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: /mesh attribute n[%d] = %d, expected 1..50000000", path,
                            a, m->n[a]);
            break;
        }
        hsize_t rows, cols;   /* the shape first: n must not allocate what the file does not hold */
        if (r_shape(g, en[a], &rows, &cols) != 0 || rows != (hsize_t)m->n[a] + 1 || cols != 1) {
            c.err = 1;
            cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: /mesh/%s: expected %d x 1 values (n[%d] = %d), found %llu x %llu",
                            path, en[a], m->n[a] + 1, a, m->n[a], (unsigned long long)rows, (unsigned long long)cols);
            break;
        }
        m->edges[a] = malloc(sizeof(double) * (size_t)(m->n[a] + 1));
        if (!m->edges[a]) { c.err = 2; cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory"); break; }
        r_dset(&c, g, "mesh", en[a], m->edges[a], (hsize_t)m->n[a] + 1, 1, 0);
    }
    g_close(g);
    if (c.err) goto fail;
    if ((rc = v_mesh_input(&v, m->geom, m->n, m->ek.bbar, m->edges)) != CM_OK) goto fail_rc;
    if ((rc = ms_model_build_mesh(m)) != CM_OK) {
        cm_error_prefix("%s: /mesh", path);
        if (rc == CM_ERR_FORMAT) rc = CM_ERR_INPUT;
        goto fail_rc;
    }
mesh_done:;
    /* counts of materials and boundaries before allocating */
    hid_t gm = r_group(&c, f, "materials"), gb = r_group(&c, f, "boundaries");
    m->n_mat = count_children(gm);
    m->n_bc = count_children(gb);
    if (!c.err && (m->n_mat < 1 || m->n_bc < 0)) {
        c.err = 1;
        cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: /materials: %d materials, expected at least one", path,
                        m->n_mat);
    }
    if (!c.err) {
        m->mat = calloc((size_t)m->n_mat, sizeof *m->mat);
        m->bc = calloc((size_t)m->n_bc + 1, sizeof *m->bc);
        if (!m->mat || !m->bc) { c.err = 2; cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory"); }
    }
    for (int i = 0; i < m->n_mat && !c.err; i++) {
        char nm[16], obj[64];
        snprintf(nm, sizeof nm, "%03d", i);
        snprintf(obj, sizeof obj, "/materials/%s", nm);
        hid_t h = r_group(&c, gm, nm);
        r_s(&c, h, obj, "label", m->mat[i].label, sizeof m->mat[i].label);
        r_members(&c, h, obj, &m->mat[i], MAT_MEMBERS, NMEM(MAT_MEMBERS));
        const ms_mat_ops *ops = ms_mat_find_id(ms_mat_builtin(), m->mat[i].model); /* NULL: sav_check refuses it */
        m->mat[i].ops = ops;
        for (int k = 0; ops && k < ops->n_par && !c.err; k++) {
            char an[80];
            snprintf(an, sizeof an, "par_%s", ops->par_names[k]);
            m->mat[i].par[k] = r_d(&c, h, obj, an);
        }
        g_close(h);
    }
    for (int i = 0; i < m->n_bc && !c.err; i++) {
        char nm[16], obj[64];
        snprintf(nm, sizeof nm, "%03d", i);
        snprintf(obj, sizeof obj, "/boundaries/%s", nm);
        hid_t h = r_group(&c, gb, nm);
        r_s(&c, h, obj, "label", m->bc[i].label, sizeof m->bc[i].label);
        r_members(&c, h, obj, &m->bc[i], BC_MEMBERS, NMEM(BC_MEMBERS));
        g_close(h);
    }
    g_close(gm); g_close(gb);
    if (c.err) goto fail;
    if ((rc = ms_model_alloc(m)) != CM_OK) goto fail_rc;
    g = r_group(&c, f, "control");
    r_members(&c, g, "/control", m, CTRL_MEMBERS, NMEM(CTRL_MEMBERS));
    g_close(g);
    if (!c.err && (m->layer_mat < -1 || m->layer_mat >= m->n_mat || isinf(m->well_zmin_m) ||
                   isinf(m->well_zmax_m) || isnan(m->well_zmin_m) != isnan(m->well_zmax_m) ||
                   m->well_zmin_m > m->well_zmax_m)) {
        c.err = 1;   /* deposit outputs (deposit.h): a material index, a z range or NAN */
        cm_error_set_at(__FILE__, __LINE__, CM_ERR_FORMAT, "%s: /control: layer_mat %d or well_z %g %g out of range",
                        path, m->layer_mat, m->well_zmin_m, m->well_zmax_m);
    }
    hsize_t nz = (hsize_t)m->nz, ng = nz * (hsize_t)m->ngp, nn = (hsize_t)m->nn;
    g = r_group(&c, f, "zone");
    r_dset(&c, g, "zone", "material", m->zmat, nz, 1, 1);
    r_dset(&c, g, "zone", "bulk_modulus", m->K, nz, 1, 0);
    r_dset(&c, g, "zone", "shear_modulus", m->G, nz, 1, 0);
    r_dset(&c, g, "zone", "cohesion", m->coh, nz, 1, 0);
    r_dset(&c, g, "zone", "pore_pressure", m->pp, nz, 1, 0);
    r_dset(&c, g, "zone", "temperature", m->temp, nz, 1, 0);
    r_dset(&c, g, "zone", "sat_hydrate", m->sh, nz, 1, 0);
    r_dset(&c, g, "zone", "sat_ice", m->si, nz, 1, 0);
    r_dset(&c, g, "zone", "pore_pressure_target", m->pp_t, nz, 1, 0);
    r_dset(&c, g, "zone", "temperature_target", m->temp_t, nz, 1, 0);
    r_dset(&c, g, "zone", "pore_pressure_ref", m->pp0, nz, 1, 0);
    r_dset(&c, g, "zone", "temperature_ref", m->temp0, nz, 1, 0);
    r_dset(&c, g, "zone", "porosity", m->poro, nz, 1, 0);
    r_dset(&c, g, "zone", "vol_strain_last", m->ev_last, nz, 1, 0);
    r_dset(&c, g, "zone", "pore_pressure_last", m->pp_last, nz, 1, 0);
    g_close(g);
    g = r_group(&c, f, "gp");
    r_dset(&c, g, "gp", "stress_effective", m->sig, ng, 6, 0);
    r_dset(&c, g, "gp", "strain", m->eps, ng, 6, 0);
    r_dset(&c, g, "gp", "plastic_strain", m->epsp, ng, 6, 0);
    r_dset(&c, g, "gp", "plastic_eq", m->epeq, ng, 1, 0);
    r_dset(&c, g, "gp", "flags", m->flags, ng, 1, 1);
    g_close(g);
    g = r_group(&c, f, "node");
    r_dset(&c, g, "node", "displacement", m->u, nn, (hsize_t)m->dim, 0);
    if (!c.err) {
        size_t nd = (size_t)m->nn * m->dim;
        int *mask = malloc(sizeof(int) * (nd ? nd : 1));
        double *val = malloc(sizeof(double) * (nd ? nd : 1));
        if (!mask || !val) { c.err = 2; cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory"); }
        r_dset(&c, g, "node", "prescribed_mask", mask, nn, (hsize_t)m->dim, 1);
        r_dset(&c, g, "node", "prescribed_value", val, nn, (hsize_t)m->dim, 0);
        for (size_t d = 0; d < nd && !c.err; d++) {
            if (mask[d] != 0 && mask[d] != 1) {
                c.err = 1;
                cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: /node/prescribed_mask[%zu][%zu] = %d, expected 0 or 1",
                                path, d / (size_t)m->dim, d % (size_t)m->dim, mask[d]);
            } else if (!isfinite(val[d])) {   /* written 0 where free: any other value is damage */
                c.err = 1;
                cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: /node/prescribed_value[%zu][%zu] = %g, expected a finite number",
                                path, d / (size_t)m->dim, d % (size_t)m->dim, val[d]);
            } else {
                m->u_presc[d] = mask[d] ? val[d] : NAN;
            }
        }
        free(mask); free(val);
    }
    g_close(g);
    g = r_group(&c, f, "counters");
    r_members(&c, g, "/counters", m, COUNT_MEMBERS, NMEM(COUNT_MEMBERS));
    m->n_solves = (long)r_i(&c, g, "/counters", "n_solves");
    m->n_newton = (long)r_i(&c, g, "/counters", "n_newton");
    m->n_substeps_done = (long)r_i(&c, g, "/counters", "n_substeps");
    m->n_cuts = (long)r_i(&c, g, "/counters", "n_cuts");
    m->step = r_i(&c, g, "/counters", "step");
    r_s(&c, g, "/counters", "scheme", m->scheme, sizeof m->scheme);
    g_close(g);
    if (!c.err && m->n_solves < 0) {
        c.err = 1;
        cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: /counters attribute n_solves = %ld, expected >= 0", path,
                        m->n_solves);
    }
    g = r_group(&c, f, "history");
    int nh = count_children(g);
    if (!c.err && nh > 0) {
        m->hist = calloc((size_t)nh, sizeof *m->hist);
        if (!m->hist) { c.err = 2; cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory"); }
        for (int i = 0; i < nh && !c.err; i++) {
            char nm[16], obj[64];
            snprintf(nm, sizeof nm, "%03d", i);
            snprintf(obj, sizeof obj, "/history/%s", nm);
            hid_t hh = r_group(&c, g, nm);
            ms_history *h = &m->hist[i];
            m->n_hist = i + 1;
            r_s(&c, hh, obj, "name", h->name, sizeof h->name);
            h->kind = r_int(&c, hh, obj, "kind");
            h->index = r_int(&c, hh, obj, "index");
            h->comp = r_int(&c, hh, obj, "comp");
            hsize_t d = 0, cols = 1;
            if (!c.err && hh >= 0 && H5Lexists(hh, "values", H5P_DEFAULT) <= 0) {
                c.err = 1;
                cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: %s/values is missing", path, obj);
            } else if (!c.err && (r_shape(hh, "values", &d, &cols) != 0 || cols != 1 ||
                                  d > (hsize_t)m->n_solves)) {
                /* one value per solve since the history was added: at most n_solves */
                c.err = 1;
                cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT,
                                "%s: %s/values: %llu x %llu values, expected one column of at most %ld (one per solve)",
                                path, obj, (unsigned long long)d, (unsigned long long)cols, m->n_solves);
            }
            if (!c.err) {
                h->cap = (int)d + 8;
                h->v = malloc(sizeof(double) * (size_t)h->cap);
                h->n = (int)d;
                if (!h->v) { c.err = 2; cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory"); }
                r_dset(&c, hh, obj + 1, "values", h->v, d, 1, 0);
            }
            g_close(hh);
        }
    }
    g_close(g);
    if (c.err) goto fail;
    if ((rc = sav_check(m, &v)) != CM_OK) goto fail_rc;
    H5Fclose(f);
    *out = m;
    return CM_OK;
fail:
    rc = c.err == 2 ? CM_ERR_NOMEM : CM_ERR_INPUT;
    if (!cm_error_msg()[0]) cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: damaged SAV", path);
fail_rc:
    H5Fclose(f);
    ms_model_free(m);
    return rc;
}

/* ---- copying -------------------------------------------------------------------- */

#define COPY_ARR(dst, src, count) memcpy((dst), (src), sizeof *(dst) * (size_t)(count))

/* m's histories made s's (names, kinds, values), allocating first: on failure (CM_ERR_NOMEM)
 * m's histories are as they were. A count that differs gets a new array (capacity n + 8 each,
 * as ms_sav_read gives); the same count keeps m's value arrays, grown where too small. */
static int copy_histories(ms_model *m, const ms_model *s)
{
    if (m->n_hist != s->n_hist) {
        ms_history *h = s->n_hist > 0 ? calloc((size_t)s->n_hist, sizeof *h) : NULL;
        int ok = s->n_hist == 0 || h != NULL;
        for (int i = 0; ok && i < s->n_hist; i++) {
            h[i].cap = s->hist[i].n + 8;
            h[i].v = malloc(sizeof(double) * (size_t)h[i].cap);
            ok = h[i].v != NULL;
        }
        if (!ok) {
            for (int i = 0; h && i < s->n_hist; i++) free(h[i].v);
            free(h);
            CM_FAIL(CM_ERR_NOMEM, "out of memory copying a model's histories");
        }
        for (int i = 0; i < m->n_hist; i++) free(m->hist[i].v);
        free(m->hist);
        m->hist = h;
        m->n_hist = s->n_hist;
    } else {
        for (int i = 0; i < s->n_hist; i++) {
            if (m->hist[i].cap >= s->hist[i].n) continue;
            double *v = realloc(m->hist[i].v, sizeof(double) * (size_t)(s->hist[i].n + 8));
            if (!v) CM_FAIL(CM_ERR_NOMEM, "out of memory copying a model's histories");
            m->hist[i].v = v;
            m->hist[i].cap = s->hist[i].n + 8;
        }
    }
    for (int i = 0; i < s->n_hist; i++) {
        const ms_history *hs = &s->hist[i];
        ms_history *h = &m->hist[i];
        snprintf(h->name, sizeof h->name, "%s", hs->name);
        h->kind = hs->kind;
        h->index = hs->index;
        h->comp = hs->comp;
        h->n = hs->n;
        COPY_ARR(h->v, hs->v, h->n);
    }
    return CM_OK;
}

/* Everything the SAV holds but the mesh, from s into m, whose mesh is s's (same_mesh) and
 * whose arrays are allocated for it (ms_model_alloc; n_mat materials, n_bc boundaries):
 * what ms_sav_read of ms_sav_write(s) sets. On failure (out of memory for the histories,
 * the only allocation) m is as it was. */
static int copy_state(ms_model *m, const ms_model *s)
{
    CM_TRY(copy_histories(m, s));
    snprintf(m->scene, sizeof m->scene, "%s", s->scene);
    m->ek.bbar = s->ek.bbar;
    COPY_ARR(m->mat, s->mat, m->n_mat);
    COPY_ARR(m->bc, s->bc, m->n_bc);
    /* /control */
    m->ratio_target = s->ratio_target;
    m->ratio_kind = s->ratio_kind;
    m->max_newton = s->max_newton;
    m->substeps = s->substeps;
    m->max_cuts = s->max_cuts;
    m->plasticity = s->plasticity;
    m->gravity_m_s2 = s->gravity_m_s2;
    m->temperature_ref_k = s->temperature_ref_k;
    m->max_disp_m = s->max_disp_m;
    m->linear_solver = s->linear_solver;
    m->fault = NULL;   /* not the SAV's: the program sets its own before a solve */
    m->reset_displacement = s->reset_displacement;
    m->layer_mat = s->layer_mat;
    m->well_zmin_m = s->well_zmin_m;
    m->well_zmax_m = s->well_zmax_m;
    /* /zone, /gp, /node */
    size_t nz = (size_t)m->nz, ng = nz * (size_t)m->ngp, nd = (size_t)m->nn * (size_t)m->dim;
    COPY_ARR(m->zmat, s->zmat, nz);
    double *const zd[] = {m->K, m->G, m->coh, m->pp, m->temp, m->sh, m->si, m->pp_t, m->temp_t, m->pp0,
                          m->temp0, m->poro, m->ev_last, m->pp_last};
    const double *const zs[] = {s->K, s->G, s->coh, s->pp, s->temp, s->sh, s->si, s->pp_t, s->temp_t, s->pp0,
                                s->temp0, s->poro, s->ev_last, s->pp_last};
    for (size_t i = 0; i < sizeof zd / sizeof zd[0]; i++) COPY_ARR(zd[i], zs[i], nz);
    COPY_ARR(m->sig, s->sig, 6 * ng);
    COPY_ARR(m->eps, s->eps, 6 * ng);
    COPY_ARR(m->epsp, s->epsp, 6 * ng);
    COPY_ARR(m->epeq, s->epeq, ng);
    COPY_ARR(m->flags, s->flags, ng);
    COPY_ARR(m->u, s->u, nd);
    for (size_t d = 0; d < nd; d++) m->u_presc[d] = isnan(s->u_presc[d]) ? NAN : s->u_presc[d];
    /* /counters */
    m->last_ratio = s->last_ratio;
    m->last_status = s->last_status;
    m->iteration = s->iteration;
    m->time_s = s->time_s;
    m->dt_s = s->dt_s;
    m->n_solves = s->n_solves;
    m->n_newton = s->n_newton;
    m->n_substeps_done = s->n_substeps_done;
    m->n_cuts = s->n_cuts;
    m->step = s->step;
    snprintf(m->scheme, sizeof m->scheme, "%s", s->scheme);
    return CM_OK;
}

int ms_sav_clone(const ms_model *s, ms_model **out)
{
    *out = NULL;
    ms_model *m = calloc(1, sizeof *m);
    if (!m) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    int rc = CM_OK;
    m->geom = s->geom;
    memcpy(m->n, s->n, sizeof m->n);
    m->ek.bbar = s->ek.bbar;
    if (s->general) {
        rc = ms_model_general_mesh(m, s->nn, cm_mesh_nodes(s->mesh), s->nz, cm_mesh_cell_nodes(s->mesh),
                                   cm_mesh_volumes(s->mesh), cm_mesh_centers(s->mesh));
        if (rc != CM_OK) goto fail;
    } else {
        for (int a = 0; a < 3; a++) {
            m->edges[a] = malloc(sizeof(double) * (size_t)(m->n[a] + 1));
            if (!m->edges[a]) goto nomem;
            COPY_ARR(m->edges[a], s->edges[a], m->n[a] + 1);
        }
        if ((rc = ms_model_build_mesh(m)) != CM_OK) goto fail;
    }
    m->n_mat = s->n_mat;
    m->n_bc = s->n_bc;
    m->mat = calloc((size_t)m->n_mat, sizeof *m->mat);
    m->bc = calloc((size_t)m->n_bc + 1, sizeof *m->bc);
    if (!m->mat || !m->bc) goto nomem;
    if ((rc = ms_model_alloc(m)) != CM_OK) goto fail;
    if ((rc = copy_state(m, s)) != CM_OK) goto fail;
    *out = m;
    return CM_OK;
nomem:
    rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory copying a model");
fail:
    ms_model_free(m);
    return rc;
}

/* d holds the mesh a clone of s builds: the same kind, sizes and element, and the same
 * coordinates to the bit (edges, or a general mesh's nodes, cells, volumes and centres);
 * then every mesh-derived member of d (sides, box, counts) is what the clone computes. */
static int same_mesh(const ms_model *d, const ms_model *s)
{
    if (d->general != s->general || d->geom != s->geom || memcmp(d->n, s->n, sizeof d->n) != 0 || d->nn != s->nn ||
        d->nz != s->nz || d->dim != s->dim || d->npz != s->npz || d->ngp != s->ngp || d->ek.dim != s->ek.dim ||
        d->ek.axi != s->ek.axi || d->ek.thickness_m != s->ek.thickness_m || !d->mesh || !s->mesh)
        return 0;
    if (!s->general) {
        for (int a = 0; a < 3; a++)
            if (memcmp(d->edges[a], s->edges[a], sizeof(double) * (size_t)(s->n[a] + 1)) != 0) return 0;
        return 1;
    }
    const cm_mesh *a = d->mesh, *b = s->mesh;
    size_t nn = (size_t)s->nn, nz = (size_t)s->nz;
    return cm_mesh_n_nodes(a) == s->nn && cm_mesh_n_cells(a) == s->nz &&
           memcmp(cm_mesh_nodes(a), cm_mesh_nodes(b), sizeof(double) * 3 * nn) == 0 &&
           memcmp(cm_mesh_cell_nodes(a), cm_mesh_cell_nodes(b), sizeof(int) * 8 * nz) == 0 &&
           memcmp(cm_mesh_volumes(a), cm_mesh_volumes(b), sizeof(double) * nz) == 0 &&
           memcmp(cm_mesh_centers(a), cm_mesh_centers(b), sizeof(double) * 3 * nz) == 0;
}

int ms_sav_clone_into(ms_model **dst, const ms_model *s)
{
    ms_model *d = *dst;
    if (d == s) return CM_OK;
    if (d && same_mesh(d, s) && d->n_mat == s->n_mat && d->n_bc == s->n_bc) return copy_state(d, s);
    ms_model *n = NULL;
    CM_TRY(ms_sav_clone(s, &n));
    ms_model_free(d);
    *dst = n;
    return CM_OK;
}
