/* fs_model.c - the flow model from a scene (see fs_model.h for the keys). */
#include "fs_model.h"
#include "fs_state.h"
#include "fs_props.h"
#include "fs_initial.h"
#include "fs_well.h"
#include "fs_tough.h"
#include "common/mesh_file.h"
#include "common/status.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const double DAY = 86400.0;

const char *fs_equation_name(const fs_model *m, int k)
{
    if (k == FS_EQ_W) return "water";
    if (k == FS_EQ_M) return "methane";
    if (k == m->eq_h) return "hydrate";
    if (k == m->eq_s) return "salt";
    if (k == m->eq_e) return "energy";
    return "?";
}

void fs_model_free(fs_model *m)
{
    if (!m) return;
    cm_mesh_free(m->mesh);
    free(m->mat);
    free(m->cell_mat);
    free(m->bnd);
    free(m->src);
    free(m->src_tab);
    free(m->cell_fixed);
    free(m->mon);
    free(m->out_times);
    fs_init_field_free(m->init_field);
    for (int i = 0; i < m->n_well; i++) fs_well_clear(&m->well[i]);
    free(m->well);
    free(m->cell_well);
    free(m->cell_well_slot);
    free(m);
}

/* Temperature from either key; K inside. */
static int get_temperature(const cm_section *s, int required, double def_k, double *t_k)
{
    int has_c = cm_section_has(s, "temperature_degC"), has_k = cm_section_has(s, "temperature_k");
    if (has_c && has_k) return cm_section_error(s, "temperature_k", "give temperature_degC or temperature_k, not both");
    if (has_c) {
        double c;
        CM_TRY(cm_get_double(s, "temperature_degC", &CM_R_TEMP_DEGC, &c));
        *t_k = c + 273.15;
        return CM_OK;
    }
    if (has_k) return cm_get_double(s, "temperature_k", &CM_R_TEMP_K, t_k);
    if (required) return cm_section_error(s, NULL, "missing temperature_degC (or temperature_k)");
    *t_k = def_k;
    return CM_OK;
}

static int get_time(const cm_section *s, const char *base, int required, double def_s, double *out_s)
{
    char ks[64], kd[64];
    snprintf(ks, sizeof ks, "%s_s", base);
    snprintf(kd, sizeof kd, "%s_d", base);
    int hs = cm_section_has(s, ks), hd = cm_section_has(s, kd);
    if (hs && hd) return cm_section_error(s, kd, "give %s or %s, not both", ks, kd);
    if (hd) { CM_TRY(cm_get_double(s, kd, &CM_R_TIME_D, out_s)); *out_s *= DAY; return CM_OK; }
    if (hs || required) return cm_get_double(s, ks, &CM_R_TIME_S, out_s);
    *out_s = def_s;
    return CM_OK;
}

/* A cell named by index (cell = N), by a point (cell_xyz_m = x y z) or, on a mesh read
 * from a TOUGH file, by its element name (element = NAME). */
static int get_cell(const fs_model *m, const cm_section *s, int *cell)
{
    int given = cm_section_has(s, "cell") + cm_section_has(s, "cell_xyz_m") + cm_section_has(s, "element");
    if (given > 1) return cm_section_error(s, "cell", "give one of cell, cell_xyz_m and element");
    if (cm_section_has(s, "element")) {
        const char *nm;
        CM_TRY(cm_get_string_opt(s, "element", "", &nm));
        for (int c = 0; c < m->n_cells; c++) {
            const char *e = cm_mesh_cell_name(m->mesh, c);
            if (!e) break;
            /* TOUGH names are 5 characters with significant blanks: compare padded */
            char a[9], b[9];
            snprintf(a, sizeof a, "%-5.8s", e);
            snprintf(b, sizeof b, "%-5.8s", nm);
            if (!strcmp(a, b)) { *cell = c; return CM_OK; }
        }
        return cm_section_error(s, "element", "no element named '%s' in the mesh%s", nm,
                                cm_mesh_is_structured(m->mesh) ? " (element names come from a [mesh] file)" : " file");
    }
    if (cm_section_has(s, "cell_xyz_m") && !cm_mesh_is_structured(m->mesh)) {
        double p[3];
        int n;
        CM_TRY(cm_get_doubles(s, "cell_xyz_m", &CM_R_COORD_M, 3, 3, p, &n));
        *cell = cm_mesh_find_cell(m->mesh, p[0], p[1], p[2]); /* the nearest centre */
        return CM_OK;
    }
    if (cm_section_has(s, "cell")) {
        long c;
        CM_TRY(cm_get_int(s, "cell", 0, m->n_cells - 1, &c));
        *cell = (int)c;
        return CM_OK;
    }
    double p[3];
    int n, dims[3];
    CM_TRY(cm_get_doubles(s, "cell_xyz_m", &CM_R_COORD_M, 3, 3, p, &n));
    /* a point outside the mesh's box is a mistake, not the nearest edge cell; the
     * tolerance (1e-9 of the largest extent) keeps a point on a face inside */
    cm_mesh_dims(m->mesh, dims);
    const double *e[3] = {cm_mesh_edges(m->mesh, 0), cm_mesh_edges(m->mesh, 1), cm_mesh_edges(m->mesh, 2)};
    double ext = 0;
    for (int a = 0; a < 3; a++) ext = fmax(ext, e[a][dims[a]] - e[a][0]);
    for (int a = 0; a < 3; a++)
        if (p[a] < e[a][0] - 1e-9 * ext || p[a] > e[a][dims[a]] + 1e-9 * ext)
            return cm_section_error(s, "cell_xyz_m", "the point (%g, %g, %g) m lies outside the mesh, which spans "
                                    "x [%g, %g], y [%g, %g], z [%g, %g] m", p[0], p[1], p[2], e[0][0], e[0][dims[0]],
                                    e[1][0], e[1][dims[1]], e[2][0], e[2][dims[2]]);
    *cell = cm_mesh_find_cell(m->mesh, p[0], p[1], p[2]);
    return CM_OK;
}

static int read_fixed_state(const fs_model *m, const cm_section *s, fs_fixed_state *f, int is_init)
{
    const char *name;
    CM_TRY(cm_get_string(s, "state", &name));
    f->state = fs_state_from_name(name);
    if (f->state >= 0 && m->kinetic) {
        /* kinetic model: hydrate is a component; the state names the fluid phases only */
        static const int fluid_of[FS_NSTATES] = {FS_GAS, FS_AQU, FS_AQG, FS_ICG, FS_AQU, FS_ICG,
                                                 FS_AQG, FS_AIG, FS_AIG, FS_ICG, FS_AIG, FS_GAS};
        f->state = fluid_of[f->state];
    }
    if (f->state < 0)
        return cm_section_error(s, "state", "unknown phase state '%s' (expected one of Gas, Aqu, AqG, IcG, "
                                "AqH, IcH, AGH, AIG, AIH, IGH, QuP, GsH)", name);
    unsigned ph = fs_state_phases(f->state);
    if (m->kinetic && fs_state_from_name(name) >= 0) ph = fs_state_phases(fs_state_from_name(name));
    if ((ph & (1u << FS_H)) && !m->hydrate)
        return cm_section_error(s, "state", "state %s holds hydrate but [physics] hydrate = none", name);
    if ((ph & (1u << FS_I)) && !m->ice)
        return cm_section_error(s, "state", "state %s holds ice but ice is off ([physics] ice)", name);
    int needs_p = !(f->state == FS_AGH || f->state == FS_IGH || f->state == FS_QUP);
    if (needs_p) CM_TRY(cm_get_double(s, "pressure_pa", &CM_R_PRESSURE_PA, &f->p_pa));
    int needs_t = !(f->state == FS_AIG || f->state == FS_AIH || f->state == FS_QUP);
    CM_TRY(get_temperature(s, needs_t, 273.15, &f->t_k));
    CM_TRY(cm_get_double_opt(s, "sat_hydrate", &CM_R_UNIT, 0, &f->s_h));
    CM_TRY(cm_get_double_opt(s, "sat_gas", &CM_R_UNIT, 0, &f->s_g));
    CM_TRY(cm_get_double_opt(s, "sat_ice", &CM_R_UNIT, 0, &f->s_i));
    CM_TRY(cm_get_double_opt(s, "x_methane_aqueous", &CM_R_UNIT_LT1, 0, &f->x_ma));
    if (m->salt) CM_TRY(cm_get_double_opt(s, "x_salt", &(cm_range){0, 0.25, 0, 0}, 0, &f->x_s));
    if (f->state == FS_GSH) CM_TRY(fs_gsh_saturations(s, f));
    if (f->s_h + f->s_g + f->s_i > 1.0 && f->state != FS_GSH)
        return cm_section_error(s, NULL, "sat_hydrate + sat_gas + sat_ice = %g > 1", f->s_h + f->s_g + f->s_i);
    double want_h = (ph & (1u << FS_H)) ? 1 : 0, want_g = (ph & (1u << FS_G)) ? 1 : 0, want_i = (ph & (1u << FS_I)) ? 1 : 0;
    if (m->kinetic && f->s_h > 0) want_h = 1; /* any fluid state may hold kinetic hydrate */
    if ((f->s_h > 0) != (want_h > 0) && f->state != FS_GAS)
        return cm_section_error(s, "sat_hydrate", "state %s %s hydrate: sat_hydrate must be %s", name,
                                want_h ? "holds" : "has no", want_h ? "> 0" : "0");
    if ((f->s_g > 0) != (want_g > 0) && f->state != FS_GAS)
        return cm_section_error(s, "sat_gas", "state %s %s gas: sat_gas must be %s", name,
                                want_g ? "holds" : "has no", want_g ? "> 0" : "0");
    if ((f->s_i > 0) != (want_i > 0))
        return cm_section_error(s, "sat_ice", "state %s %s ice: sat_ice must be %s", name,
                                want_i ? "holds" : "has no", want_i ? "> 0" : "0");
    /* a phase the state holds: below a saturation of 1e-6 it is absent in all but name
     * (1e-300 passed as "> 0") */
    static const char *const sat_keys[3] = {"sat_hydrate", "sat_gas", "sat_ice"};
    const double sat[3] = {f->s_h, f->s_g, f->s_i};
    for (int k = 0; k < 3; k++)
        if (sat[k] > 0 && sat[k] < 1e-6)
            return cm_section_error(s, sat_keys[k], "%g: a phase the state holds needs a saturation of at least 1e-6",
                                    sat[k]);
    (void)is_init;
    return CM_OK;
}

static int read_material(fs_model *m, const cm_section *s, fs_material *mt, unsigned char *mask)
{
    snprintf(mt->name, sizeof mt->name, "%s", cm_section_label(s));
    CM_TRY(cm_get_double(s, "porosity", &CM_R_POROSITY, &mt->phi0));
    double k[3];
    int nk;
    CM_TRY(cm_get_doubles(s, "permeability_m2", &CM_R_PERM_M2, 1, 3, k, &nk));
    if (nk == 2) return cm_section_error(s, "permeability_m2", "give 1 value (isotropic) or 3 (kx ky kz)");
    for (int a = 0; a < 3; a++) mt->k_m2[a] = nk == 1 ? k[0] : k[a];
    CM_TRY(cm_get_double_opt(s, "pore_compressibility_1_pa", &CM_R_COMPRESS_1_PA, 0, &mt->comp_1_pa));
    CM_TRY(cm_get_double_opt(s, "thermal_expansivity_1_k", &CM_R_EXPAN_1_K, 0, &mt->expan_1_k));
    CM_TRY(cm_get_double_opt(s, "grain_density_kg_m3", &CM_R_DENSITY_KG_M3, 2600, &mt->rho_r));
    CM_TRY(cm_get_double_opt(s, "grain_heat_capacity_j_kg_k", &CM_R_HEAT_CAP_J_KG_K, 1000, &mt->c_r));
    CM_TRY(cm_get_double_opt(s, "conductivity_dry_w_m_k", &CM_R_COND_W_M_K, 0.5, &mt->lam_dry));
    CM_TRY(cm_get_double_opt(s, "conductivity_wet_w_m_k", &CM_R_COND_W_M_K, 3.1, &mt->lam_wet));
    static const char *const rps[] = {"stone", "corey", "power", NULL};
    int rp;
    CM_TRY(cm_get_choice_opt(s, "relperm", rps, 0, &rp));
    mt->rp = (fs_relperm_kind)rp;
    /* relative-permeability exponent: Corey/Stone/power fits use 1-6; 20 is a step function */
    CM_TRY(cm_get_double_opt(s, "relperm_n", &(cm_range){0.1, 20, 0, 0}, 3.0, &mt->rp_n));
    CM_TRY(cm_get_double_opt(s, "s_lr", &CM_R_UNIT_LT1, 0.12, &mt->s_lr));
    CM_TRY(cm_get_double_opt(s, "s_gr", &CM_R_UNIT_LT1, 0.02, &mt->s_gr));
    if (mt->s_lr + mt->s_gr >= 1) return cm_section_error(s, "s_gr", "s_lr + s_gr must be < 1");
    static const char *const bases[] = {"pore", "fluid", NULL};
    CM_TRY(cm_get_choice_opt(s, "saturation_basis", bases, 0, &mt->sat_fluid_basis));
    static const char *const pcs[] = {"none", "vangenuchten", NULL};
    int pc;
    CM_TRY(cm_get_choice_opt(s, "capillary", pcs, 0, &pc));
    mt->pc = (fs_cap_kind)pc;
    /* van Genuchten alpha = 1/entry pressure: entry pressures of 1 Pa to 1 GPa */
    CM_TRY(cm_get_double_opt(s, "vg_alpha_1_pa", &(cm_range){1e-9, 1, 0, 0}, 1e-5, &mt->vg_alpha));
    /* van Genuchten m in (0, 1); fits of soils and sediments give 0.1-0.9 */
    CM_TRY(cm_get_double_opt(s, "vg_m", &(cm_range){0.01, 0.99, 0, 0}, 0.45, &mt->vg_m));
    CM_TRY(cm_get_double_opt(s, "vg_s_lr", &CM_R_UNIT_LT1, 0.11, &mt->vg_slr));
    CM_TRY(cm_get_double_opt(s, "pc_max_pa", &CM_R_PRESSURE_PA, 1e6, &mt->pc_max));
    static const char *const krs[] = {"none", "epm", "power", NULL};
    int kr;
    CM_TRY(cm_get_choice_opt(s, "perm_reduction", krs, 0, &kr));
    mt->kred = (fs_permred_kind)kr;
    /* permeability-reduction exponent: EPM fits give N = 3-15 (T+H manual); 50 is a wall */
    CM_TRY(cm_get_double_opt(s, "perm_reduction_n", &(cm_range){0.01, 50, 0, 0}, 3.0, &mt->kred_n));
    CM_TRY(cm_get_double_opt(s, "perm_reduction_phi_c", &CM_R_UNIT_LT1, 0.0, &mt->kred_phic));
    if (!cm_section_has(s, "region_m") && !cm_mesh_is_structured(m->mesh)) {
        /* a mesh from a file: the material of its elements by name (TOUGH's MA1 MA2) */
        int any = 0;
        for (int c = 0; c < m->n_cells; c++) {
            const char *t = cm_mesh_cell_tag(m->mesh, c);
            if (t && !strcmp(t, mt->name)) { mask[c] = 1; any = 1; }
        }
        if (any) return CM_OK;
        int tagged = 0;
        for (int c = 0; c < m->n_cells && !tagged; c++) tagged = cm_mesh_cell_tag(m->mesh, c) != NULL;
        if (tagged)
            return cm_section_error(s, "region_m", "no element of the mesh file has material '%s' (and no region_m "
                                    "box is given)", mt->name);
    }
    if (cm_section_has(s, "region_m")) {
        double box[6];
        int nb;
        CM_TRY(cm_get_doubles(s, "region_m", &CM_R_COORD_M, 6, 6, box, &nb));
        if (cm_mesh_select_box(m->mesh, box, mask) == 0)
            return cm_section_error(s, "region_m", "the box contains no cell centre");
    } else {
        memset(mask, 1, (size_t)m->n_cells);
    }
    return CM_OK;
}

static int read_output(fs_model *m, const cm_section *s)
{
    m->out_every = 0;
    m->tough_save = 0;
    m->element_table = 0;
    if (!s) return CM_OK;
    CM_TRY(cm_get_int_opt(s, "every_steps", 0, 1000000000L, 0, &m->out_every));
    /* DIR/SAVE at the end, in T+H's INCON layout (flowsim/fs_tough.h) */
    CM_TRY(cm_get_bool_opt(s, "tough_save", 0, &m->tough_save));
    /* the element table at every output time, as T+H prints it (flowsim/fs_tough_save.h) */
    CM_TRY(cm_get_bool_opt(s, "element_table", 0, &m->element_table));
    double t[256];
    int n = 0;
    int hs = cm_section_has(s, "times_s"), hd = cm_section_has(s, "times_d");
    if (hs && hd) return cm_section_error(s, "times_d", "give times_s or times_d, not both");
    if (hs || hd) {
        CM_TRY(cm_get_doubles(s, hs ? "times_s" : "times_d", hs ? &CM_R_TIME_S : &CM_R_TIME_D, 1, 256, t, &n));
        for (int i = 0; i < n; i++) {
            if (hd) t[i] *= DAY;
            if (i > 0 && !(t[i] > t[i - 1]))
                return cm_section_error(s, hs ? "times_s" : "times_d", "output times must increase");
        }
    }
    m->out_times = malloc(sizeof(double) * (size_t)(n + 1));
    if (!m->out_times) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    memcpy(m->out_times, t, sizeof(double) * (size_t)n);
    m->n_out = n;
    return CM_OK;
}

/* Layered start (fs_initial.h), before ice = auto is decided: the coldest temperature any
 * [initial] section gives (seafloor or region), 300 K when none. */
static int get_layered_t0(const cm_scene *sc, double *t0)
{
    *t0 = 300.0;
    for (int i = 0; i < cm_scene_n_sections(sc); i++) {
        const cm_section *s = cm_scene_section_at(sc, i);
        if (strcmp(cm_section_type(s), "initial") != 0) continue;
        static const char *const keys[] = {"temperature", "seafloor_temperature", NULL};
        for (int k = 0; keys[k]; k++) {
            char kc[64], kk[64];
            snprintf(kc, sizeof kc, "%s_degC", keys[k]);
            snprintf(kk, sizeof kk, "%s_k", keys[k]);
            double v;
            if (cm_section_has(s, kc)) { CM_TRY(cm_get_double(s, kc, &CM_R_TEMP_DEGC, &v)); v += 273.15; }
            else if (cm_section_has(s, kk)) CM_TRY(cm_get_double(s, kk, &CM_R_TEMP_K, &v));
            else continue;
            if (v < *t0) *t0 = v;
        }
    }
    return CM_OK;
}

/* [initial] incon = FILE: T+H's INCON by element (flowsim/fs_tough.h), alone in [initial]. */
static int read_incon(const fs_model *m, const cm_scene *sc, fs_init_field **out)
{
    const cm_section *ic = cm_scene_find_labeled(sc, "initial", "");
    if (ic && cm_section_has(ic, "incon")) {
        if (cm_scene_count(sc, "initial") > 1)
            return cm_section_error(ic, "incon", "an INCON file gives every cell: no [initial NAME] sections beside it");
        static const char *const other[] = {"state", "pressure_pa", "temperature_degC", "temperature_k", "sat_hydrate",
                                            "sat_gas", "sat_ice", "x_methane_aqueous", "x_salt", "seafloor_pressure_pa",
                                            "water_depth_m", NULL};
        for (int k = 0; other[k]; k++)
            if (cm_section_has(ic, other[k])) return cm_section_error(ic, other[k], "incon gives the states: no %s beside it", other[k]);
        const char *file;
        CM_TRY(cm_get_string_opt(ic, "incon", "", &file));
        char path[4096];
        CM_TRY(cm_scene_file_path(ic, "incon", file, path, sizeof path));
        return fs_tough_incon_read(m, path, out);
    }
    return fs_initial_from_scene(m, sc, out);
}

/* Each cell its own copy of its material (cell_mat[c] = c), so per-cell properties from a
 * grid or an INCON change that cell alone and the rest of flowsim is unchanged. */
static int own_materials(fs_model *m)
{
    if (m->n_mat == m->n_cells) {
        int own = 1;
        for (int c = 0; c < m->n_cells && own; c++) own = m->cell_mat[c] == c;
        if (own) return CM_OK;
    }
    fs_material *nm = malloc(sizeof *nm * (size_t)m->n_cells);
    if (!nm) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    for (int c = 0; c < m->n_cells; c++) {
        nm[c] = m->mat[m->cell_mat[c]];
        m->cell_mat[c] = c;
    }
    free(m->mat);
    m->mat = nm;
    m->n_mat = m->n_cells;
    return CM_OK;
}

/* A corner-point grid's cell properties (GRDECL PORO, PERMX/Y/Z in mD, NTG; common/grdecl.h)
 * over the cells' materials: each cell gets its own copy of its material with them, so the
 * rest of flowsim is unchanged (docs/interop.md 2). NTG multiplies the porosity and the
 * horizontal permeabilities (Eclipse's pore volume and x, y transmissibilities). [mesh]
 * properties = false keeps the materials' values. */
static int apply_cell_properties(fs_model *m, const cm_scene *sc)
{
    const cm_mesh *me = m->mesh;
    const double *poro = cm_mesh_cell_property(me, "PORO"), *kx = cm_mesh_cell_property(me, "PERMX"),
                 *ky = cm_mesh_cell_property(me, "PERMY"), *kz = cm_mesh_cell_property(me, "PERMZ"),
                 *ntg = cm_mesh_cell_property(me, "NTG");
    const cm_section *ms = cm_scene_find(sc, "mesh");
    int use = 1;
    if (ms && !cm_mesh_is_structured(me)) CM_TRY(cm_get_bool_opt(ms, "properties", 1, &use));
    if (!use || (!poro && !kx && !ky && !kz && !ntg)) return CM_OK;
    if ((kx || ky || kz) && !(kx && kz))
        return cm_section_error(ms, "file", "the grid gives %s%s%s: give PERMX and PERMZ (PERMY defaults to PERMX)",
                                kx ? "PERMX " : "", ky ? "PERMY " : "", kz ? "PERMZ" : "");
    const double MD = 9.869233e-16; /* m2 per millidarcy */
    CM_TRY(own_materials(m));
    for (int c = 0; c < m->n_cells; c++) {
        fs_material *t = &m->mat[c];
        double g = ntg ? ntg[c] : 1.0;
        if (!(g > 0 && g <= 1)) return cm_section_error(ms, "file", "cell %d: NTG %g, expected in (0, 1]", c, g);
        if (poro) {
            if (!(poro[c] > 0 && poro[c] < 1)) return cm_section_error(ms, "file", "cell %d: PORO %g, expected in (0, 1)", c, poro[c]);
            t->phi0 = poro[c] * g;
        } else if (ntg) t->phi0 *= g;
        if (kx) {
            double k[3] = {kx[c], ky ? ky[c] : kx[c], kz[c]};
            for (int a = 0; a < 3; a++)
                if (!(k[a] > 0 && k[a] < 1e7)) return cm_section_error(ms, "file", "cell %d: PERM%c %g mD, expected in (0, 1e7)", c, "XYZ"[a], k[a]);
            t->k_m2[0] = k[0] * MD * g;
            t->k_m2[1] = k[1] * MD * g;
            t->k_m2[2] = k[2] * MD;
        } else if (ntg) { t->k_m2[0] *= g; t->k_m2[1] *= g; }
    }
    return CM_OK;
}

/* An INCON's per-element porosities (fs_init_field.phi0, flowsim/fs_tough.h): each such
 * cell's own reference porosity, on its own copy of its material. */
static int apply_init_porosity(fs_model *m)
{
    const double *phi = m->init_field ? m->init_field->phi0 : NULL;
    if (!phi) return CM_OK;
    CM_TRY(own_materials(m));
    for (int c = 0; c < m->n_cells; c++)
        if (!isnan(phi[c])) m->mat[c].phi0 = phi[c];
    return CM_OK;
}

/* TOUGH's inactive elements (common/mesh_file.h: the property INACTIVE). */
static int read_fixed_cells(fs_model *m)
{
    const double *ina = cm_mesh_cell_property(m->mesh, "INACTIVE");
    if (!ina) return CM_OK;
    if (!(m->cell_fixed = calloc((size_t)m->n_cells, 1))) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    for (int c = 0; c < m->n_cells; c++) {
        m->cell_fixed[c] = ina[c] != 0;
        m->n_fixed += m->cell_fixed[c];
    }
    if (m->n_fixed == m->n_cells) CM_FAIL(CM_ERR_INPUT, "%s: every element of the mesh is inactive", cm_scene_path(m->scene));
    return CM_OK;
}

/* A source or a well in an inactive element would act on a state that is held: refused. */
static int check_fixed_cells(const fs_model *m)
{
    if (!m->cell_fixed) return CM_OK;
    for (int i = 0; i < m->n_src; i++)
        if (m->cell_fixed[m->src[i].cell])
            CM_FAIL(CM_ERR_INPUT, "%s: source '%s' is in inactive element %d (after the MESH file's 'ina' record): "
                    "inactive elements hold their state; put the source in an active element", cm_scene_path(m->scene),
                    m->src[i].name, m->src[i].cell);
    for (int c = 0; c < m->n_cells; c++)
        if (m->cell_fixed[c] && m->cell_well && m->cell_well[c] >= 0)
            CM_FAIL(CM_ERR_INPUT, "%s: a well opens in inactive element %d", cm_scene_path(m->scene), c);
    return CM_OK;
}

/* init of a layered start: the state of the top cell (last index), for the readers that
 * want one initial state (isothermal boundary temperature, exact solutions). */
static int layered_summary_state(fs_model *m)
{
    const struct fs_init_field *f = m->init_field;
    int c = m->n_cells - 1;
    memset(&m->init, 0, sizeof m->init);
    m->init.state = f->state[c];
    m->init.p_pa = f->p_ref[c];
    m->init.t_k = f->t_k[c];
    return CM_OK;
}

/* [well NAME] sections; a cell belongs to one well at most. */
static int read_wells(fs_model *m, const cm_scene *sc)
{
    m->n_well = cm_scene_count(sc, "well");
    if (m->n_well > 0 && !cm_mesh_is_structured(m->mesh))
        CM_FAIL(CM_ERR_INPUT, "%s: [well] sections need a structured [mesh] (a column or row of cells); on a mesh "
                "read from a file give the production as [source] sections by element", cm_scene_path(sc));
    m->well = calloc((size_t)m->n_well + 1, sizeof *m->well);
    m->cell_well = malloc(sizeof(int) * (size_t)m->n_cells);
    m->cell_well_slot = malloc(sizeof(int) * (size_t)m->n_cells);
    if (!m->well || !m->cell_well || !m->cell_well_slot) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    for (int c = 0; c < m->n_cells; c++) m->cell_well[c] = m->cell_well_slot[c] = -1;
    for (int i = 0, k = 0; i < cm_scene_n_sections(sc); i++) {
        const cm_section *s = cm_scene_section_at(sc, i);
        if (strcmp(cm_section_type(s), "well") != 0) continue;
        fs_well *w = &m->well[k];
        int rc = fs_well_read(m, s, w);
        if (rc) return rc;
        for (int j = 0; j < w->n; j++) {
            int c = w->cells[j];
            if (m->cell_well[c] >= 0)
                return cm_section_error(s, NULL, "cell %d is already open to [well %s]", c, m->well[m->cell_well[c]].name);
            m->cell_well[c] = k;
            m->cell_well_slot[c] = j;
        }
        k++;
    }
    return CM_OK;
}

int fs_model_from_scene(const cm_scene *sc, fs_model **out)
{
    *out = NULL;
    fs_model *m = calloc(1, sizeof *m);
    if (!m) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    int rc = CM_OK;
    unsigned char *mask = NULL;
#define TRY(e) do { rc = (e); if (rc) goto fail; } while (0)
    m->scene = sc;
    snprintf(m->scene_name, sizeof m->scene_name, "%s", cm_scene_name(sc));
    TRY(cm_scene_check_types(sc));
    TRY(cm_mesh_load(sc, &m->mesh));
    m->n_cells = cm_mesh_n_cells(m->mesh);
    /* [run] */
    const cm_section *run = cm_scene_find(sc, "run");
    if (!run) { rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: missing section [run]", cm_scene_path(sc)); goto fail; }
    const char *nm;
    TRY(cm_get_string_opt(run, "name", "", &nm));
    TRY(cm_get_string_opt(run, "title", "", &nm));
    TRY(get_time(run, "t_end", 1, 0, &m->t_end_s));
    TRY(get_time(run, "dt_init", 0, fmin(1.0, m->t_end_s), &m->dt_init_s));
    TRY(get_time(run, "dt_max", 0, m->t_end_s, &m->dt_max_s));
    TRY(get_time(run, "dt_min", 0, 1e-8, &m->dt_min_s));
    TRY(cm_get_int_opt(run, "max_steps", 1, 100000000L, 1000000L, &m->max_steps));
    if (m->dt_init_s > m->dt_max_s) m->dt_init_s = m->dt_max_s;
    /* [physics] */
    const cm_section *ph = cm_scene_find(sc, "physics");
    TRY(cm_get_bool_opt(ph, "heat", 1, &m->heat));
    static const char *const hyd[] = {"none", "equilibrium", "kinetic", NULL};
    TRY(cm_get_choice_opt(ph, "hydrate", hyd, 0, &m->hydrate));
    m->kinetic = m->hydrate == 2;
    TRY(cm_get_bool_opt(ph, "salt", 0, &m->salt));
    /* Kim-Bishnoi constants: T+H defaults (Clarke & Bishnoi 2001; prop_hydrate_eq.h) */
    /* wide around them: k0 within 1e-10..1e12 mol/(m2 Pa s) (tests use 3.6e8 as near-equilibrium),
     * an activation energy below 1 MJ/mol (stronger than any bond), the area factor 1e-6..1e6 */
    TRY(cm_get_double_opt(ph, "kinetic_k0_mol_m2_pa_s", &(cm_range){1e-10, 1e12, 0, 0}, 3.6e4, &m->kin_k0));
    TRY(cm_get_double_opt(ph, "kinetic_ea_j_mol", &(cm_range){0, 1e6, 0, 0}, 81084.2, &m->kin_ea));
    TRY(cm_get_double_opt(ph, "kinetic_area_factor", &(cm_range){1e-6, 1e6, 0, 0}, 1.0, &m->kin_fa));
    static const char *const ices[] = {"auto", "on", "off", NULL};
    int ice;
    TRY(cm_get_choice_opt(ph, "ice", ices, 0, &ice));
    TRY(cm_get_double_opt(ph, "gravity_m_s2", &CM_R_GRAVITY_M_S2, 0.0, &m->gravity));
    m->neq = 2;
    m->eq_h = m->kinetic ? m->neq++ : -1;
    m->eq_s = m->salt ? m->neq++ : -1;
    m->eq_e = m->heat ? m->neq++ : -1;
    /* hydrate enthalpy and methane EOS: own c_p + Handa reference or T+H's Kamath form; PR or SW91 (fs_props.h) */
    static const char *const henth[] = {"consistent", "kamath", NULL};
    TRY(cm_get_choice_opt(ph, "hydrate_enthalpy", henth, FS_HENTH_CONSISTENT, &m->hyd_enth));
    static const char *const eos[] = {"pr", "sw91", "sw91_table", "peng_robinson", NULL}; /* 3: PR by name */
    TRY(cm_get_choice_opt(ph, "methane_eos", eos, FS_CH4_SW91_TAB, &m->ch4_eos));
    static const char *const peqs[] = {"moridis", "clapeyron", NULL};
    TRY(cm_get_choice_opt(ph, "hydrate_equilibrium", peqs, FS_PEQ_CLAPEYRON, &m->hyd_peq));
    TRY(fs_pr_hydrate_setup(m));
    /* [initial] is read before ice = auto can be decided (it needs the temperatures) */
    const int layered = fs_initial_is_layered(sc); /* [initial NAME] sections or a seafloor column */
    const cm_section *in = layered ? cm_scene_find_labeled(sc, "initial", "") : cm_scene_find(sc, "initial");
    if (!in && !layered) { rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: missing section [initial]", cm_scene_path(sc)); goto fail; }
    if (ice == 1 && !m->heat) { rc = cm_section_error(ph, "ice", "ice needs the heat equation (heat = true)"); goto fail; }
    /* ice = auto: on when heat is solved and something can cool a cell to freezing:
     * hydrate dissociation (endothermic) or a cold initial/boundary state. */
    m->ice = ice == 1 || (ice == 0 && m->heat && m->hydrate);
    if (ice == 0 && m->heat && !m->ice) {
        double t0;
        if (layered) TRY(get_layered_t0(sc, &t0));
        else TRY(get_temperature(in, 0, 300.0, &t0));
        if (t0 < 275.15) m->ice = 1;
    }
    if (m->ice) {
        TRY(fs_pr_hyd_quadruple(m, 0.0, &m->t_q_k, &m->p_q_pa));
        double rw, hw, mw;
        fs_pr_water(1e5, 273.15, &rw, &hw, &mw);
        m->h_ice_ref = hw - fs_pr_latent_fusion();
    }
    TRY(cm_get_string_opt(in, "restart", "", &nm));
    snprintf(m->restart_path, sizeof m->restart_path, "%s", nm);
    if (!layered) {
        TRY(read_fixed_state(m, in, &m->init, 1));
        TRY(cm_get_bool_opt(in, "hydrostatic", 0, &m->hydrostatic));
        TRY(cm_get_double_opt(in, "geothermal_k_per_m", &CM_R_GRADIENT_K_M, 0, &m->geotherm_k_per_m));
    }
    if (m->kinetic && !m->heat) { rc = cm_section_error(ph, "hydrate", "the kinetic hydrate model needs heat = true"); goto fail; }
    if (!layered && !m->heat && m->init.state != FS_AQU && m->init.state != FS_AQG && m->init.state != FS_GAS &&
        m->init.state != FS_AQH && m->init.state != FS_AGH && m->init.state != FS_GSH) {
        rc = cm_section_error(in, "state", "state %s needs the heat equation", fs_state_name(m->init.state));
        goto fail;
    }
    /* materials: later sections override earlier ones where regions overlap */
    m->n_mat = cm_scene_count(sc, "material");
    if (m->n_mat == 0) { rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: no [material NAME] section", cm_scene_path(sc)); goto fail; }
    m->mat = calloc((size_t)m->n_mat, sizeof *m->mat);
    m->cell_mat = malloc(sizeof(int) * (size_t)m->n_cells);
    mask = malloc((size_t)m->n_cells);
    if (!m->mat || !m->cell_mat || !mask) { rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory"); goto fail; }
    for (int c = 0; c < m->n_cells; c++) m->cell_mat[c] = -1;
    for (int i = 0, k = 0; i < cm_scene_n_sections(sc); i++) {
        const cm_section *s = cm_scene_section_at(sc, i);
        if (strcmp(cm_section_type(s), "material") != 0) continue;
        memset(mask, 0, (size_t)m->n_cells);
        TRY(read_material(m, s, &m->mat[k], mask));
        for (int c = 0; c < m->n_cells; c++) if (mask[c]) m->cell_mat[c] = k;
        k++;
    }
    for (int c = 0; c < m->n_cells; c++)
        if (m->cell_mat[c] < 0) {
            rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT,
                "%s: cell %d has no material (the [material] region_m boxes leave it out)", cm_scene_path(sc), c);
            goto fail;
        }
    TRY(apply_cell_properties(m, sc));
    TRY(read_fixed_cells(m));
    if (layered) { /* per-cell states; init keeps the top cell's for the readers of one state */
        TRY(read_incon(m, sc, &m->init_field));
        TRY(apply_init_porosity(m));
        TRY(layered_summary_state(m));
    }
    TRY(read_wells(m, sc));
    /* boundaries */
    m->n_bnd = cm_scene_count(sc, "boundary");
    m->bnd = calloc((size_t)(m->n_bnd + 1), sizeof *m->bnd);
    m->n_src = cm_scene_count(sc, "source");
    m->src = calloc((size_t)(m->n_src + 1), sizeof *m->src);
    m->n_mon = cm_scene_count(sc, "monitor");
    m->mon = calloc((size_t)(m->n_mon + 1), sizeof *m->mon);
    if (!m->bnd || !m->src || !m->mon) { rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory"); goto fail; }
    static const char *const faces[] = {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax", NULL};
    static const char *const kinds[] = {"mass", "pressure", "heat", NULL};
    static const char *const comps[] = {"water", "methane", NULL};
    for (int i = 0, kb = 0, ks = 0, km = 0; i < cm_scene_n_sections(sc); i++) {
        const cm_section *s = cm_scene_section_at(sc, i);
        const char *ty = cm_section_type(s);
        if (strcmp(ty, "boundary") == 0) {
            fs_boundary *b = &m->bnd[kb++];
            snprintf(b->name, sizeof b->name, "%s", cm_section_label(s));
            TRY(cm_get_choice(s, "face", faces, &b->face));
            if (!cm_mesh_is_structured(m->mesh)) {
                rc = cm_section_error(s, "face", "a mesh read from a file has no faces: give boundary cells in the file "
                                      "(e.g. elements of very large volume)");
                goto fail;
            }
            if (fs_initial_face_requested(s)) TRY(fs_initial_face_check(m, s, &b->st)); /* state = initial */
            else TRY(read_fixed_state(m, s, &b->st, 0));
            TRY(cm_get_bool_opt(s, "mass_flow", 1, &b->mass_flow));
            if (!b->mass_flow && !m->heat) { rc = cm_section_error(s, "mass_flow", "a heat-only face needs heat = true"); goto fail; }
            TRY(cm_mesh_face(m->mesh, (cm_face)b->face, &b->cells, &b->area, &b->dist, &b->n));
            if (!m->heat && b->st.state != FS_STATE_INITIAL) b->st.t_k = m->init.t_k;
        } else if (strcmp(ty, "source") == 0) {
            fs_source *q = &m->src[ks++];
            snprintf(q->name, sizeof q->name, "%s", cm_section_label(s));
            int kind;
            TRY(cm_get_choice(s, "type", kinds, &kind));
            q->kind = (fs_src_kind)kind;
            TRY(get_cell(m, s, &q->cell));
            if (q->kind == FS_SRC_MASS) {
                TRY(cm_get_double(s, "rate_kg_s", &CM_R_MASS_RATE_KG_S, &q->rate_kg_s));
                TRY(cm_get_choice_opt(s, "component", comps, 0, &q->inj_component));
                TRY(cm_get_double_opt(s, "enthalpy_j_kg", &CM_R_ENTHALPY_J_KG, 1e5, &q->inj_h_j_kg));
            } else if (q->kind == FS_SRC_PRESSURE) {
                TRY(cm_get_double(s, "pressure_pa", &CM_R_PRESSURE_PA, &q->p_wb_pa));
                /* productivity index k A / L-like: (1e-25 m2 x 1e-5 m) to (1e-6 m2 x 1e6 m) */
                TRY(cm_get_double(s, "pi_m3", &(cm_range){1e-30, 1, 1, 0}, &q->pi_m3));
            } else {
                if (!m->heat) { rc = cm_section_error(s, "type", "a heat source needs [physics] heat = true"); goto fail; }
                TRY(cm_get_double(s, "heat_w", &CM_R_HEAT_RATE_W, &q->heat_w));
            }
        } else if (strcmp(ty, "monitor") == 0) {
            fs_monitor *mo = &m->mon[km++];
            snprintf(mo->name, sizeof mo->name, "%s", cm_section_label(s));
            TRY(get_cell(m, s, &mo->cell));
        }
    }
    /* [gener] file = GENER: T+H's sources by element, after the [source] sections */
    const cm_section *gs = cm_scene_find(sc, "gener");
    if (gs) {
        const char *gf;
        TRY(cm_get_string_opt(gs, "file", "", &gf));
        if (!*gf) { rc = cm_section_error(gs, "file", "expected the path of a GENER file"); goto fail; }
        char gp[4096];
        TRY(cm_scene_file_path(gs, "file", gf, gp, sizeof gp));
        TRY(fs_tough_gener_read(m, gp, &m->src, &m->n_src, &m->src_tab, &m->n_src_tab));
    }
    TRY(check_fixed_cells(m));
    /* [solver] */
    const cm_section *so = cm_scene_find(sc, "solver");
    long v;
    TRY(cm_get_int_opt(so, "newton_max", 2, 100, 10, &v));
    m->newton_max = (int)v;
    TRY(cm_get_double_opt(so, "tol_rel", &CM_R_TOL_REL, 1e-5, &m->tol_rel)); /* TOUGH2/T+H RE1 */
    TRY(cm_get_double_opt(so, "balance_tol_rel", &CM_R_TOL_REL, 1e-9, &m->balance_tol_rel));
    /* auto: the direct KLU on 1D meshes and up to 2000 unknowns, CPR-AMG GMRES above.
     * Measured (2D bench square of tools/bench.sh, 8 steps, linear-solve seconds of the
     * whole run, KLU / CPR-AMG): 400 cells 0.042 / 0.035, 1024 cells 0.14-0.23 / 0.09-0.10,
     * 2500 cells 0.57-0.65 / 0.19-0.23, 6400 cells 3.9 / 0.69, 1e4 cells 8.4 / 1.0
     * (ILU-GMRES 6.3); 1e5 cells: ILU-GMRES 140 s (see README), CPR-AMG 30 s. On the 1D
     * column of cases/depress-1d.ini (1000 cells, 331 solves) KLU has no fill and wins:
     * 0.08 s against 0.36 s (ILU-GMRES 0.16 s). 3D meshes are not measured: KLU's fill
     * grows faster there, so the 2D rule is kept. */
    static const char *const lin[] = {"klu", "umfpack", "ilu_gmres", "auto", "cpr_amg", NULL};
    int li;
    TRY(cm_get_choice_opt(so, "linear", lin, 3, &li));
    int dims[3], axes = 0;
    cm_mesh_dims(m->mesh, dims);
    for (int a = 0; a < 3; a++) axes += dims[a] > 1;
    m->linear = li == 4 ? CM_LS_CPR_AMG
              : li == 3 ? (axes <= 1 || (long)m->n_cells * m->neq <= 2000 ? CM_LS_KLU : CM_LS_CPR_AMG)
                        : (cm_ls_kind)li;
    /* the CPR pressure stage: auto = the exact sparse LU of the pressure matrix while it is
     * cheap, else the AMG (common/sparse.h). Measured on cases/bench-rz-2400.ini (graded
     * r-z, 7200 unknowns): GMRES iterations 6-22 a solve against 7-27 with the AMG, the
     * linear solve 2.0x fewer instructions (callgrind) */
    static const char *const cpp[] = {"amg", "lu", "auto", NULL};
    int cpi;
    TRY(cm_get_choice_opt(so, "cpr_pressure", cpp, 2, &cpi));
    m->cpr_pressure = cpi == 0 ? CM_CPR_P_AMG : cpi == 1 ? CM_CPR_P_LU : CM_CPR_P_AUTO;
    /* the CPR decoupling weights (common/sparse.h): quasi-IMPES or true-IMPES */
    static const char *const cpw[] = {"quasi", "true", NULL};
    int cwi;
    TRY(cm_get_choice_opt(so, "cpr_weights", cpw, 1, &cwi));
    m->cpr_weights = cwi == 1 ? CM_CPR_W_TRUE : CM_CPR_W_QUASI;
    /* Gauss-Seidel sweeps of the CPR AMG V-cycle before and after (common/sparse.h):
     * docs/physics-flow.md 3.3 gives the measurement behind the default */
#define FS_AMG_SWEEPS 1
    TRY(cm_get_int_opt(so, "amg_sweeps", 1, 8, FS_AMG_SWEEPS, &v));
    m->amg_sweeps = (int)v;
    /* the block ILU's fill level (common/sparse.h; -1: fs_sim.c's rule by the mesh) */
    TRY(cm_get_int_opt(so, "ilu_fill", -1, 8, -1, &v));
    m->ilu_fill = (int)v;
    /* its factors in single precision: 0 no, 1 yes, -1 auto (fs_sim.c) */
    TRY(cm_get_int_opt(so, "ilu_single", -1, 1, -1, &v));
    m->ilu_single = (int)v;
    TRY(cm_get_double_opt(so, "dt_grow", &(cm_range){1, 10, 0, 0}, 2.0, &m->dt_grow));
    TRY(cm_get_double_opt(so, "dt_cut", &(cm_range){0.01, 1, 0, 1}, 0.25, &m->dt_cut));
    TRY(cm_get_int_opt(so, "iter_grow", 1, 100, 4, &v));
    m->iter_grow = (int)v;
    TRY(cm_get_int_opt(so, "max_cuts", 1, 100, 25, &v));
    m->max_cuts = (int)v;
    /* Newton update limits: below 1e-4 (saturation, relative pressure) or 1 mK no step moves */
    TRY(cm_get_double_opt(so, "ds_max", &(cm_range){1e-4, 1, 0, 0}, 0.2, &m->ds_max));
    TRY(cm_get_double_opt(so, "dt_max_k", &(cm_range){1e-3, 1e3, 0, 0}, 2.0, &m->dt_max_k));
    TRY(cm_get_double_opt(so, "dp_max_rel", &(cm_range){1e-4, 100, 0, 0}, 0.2, &m->dp_max_rel));
    TRY(read_output(m, cm_scene_find(sc, "output")));
    {
        static const char *const owned[] = {"run", "physics", "material", "initial", "boundary",
                                            "source", "solver", "output", "monitor", "mesh", "well", "gener", NULL};
        TRY(cm_scene_check_unread(sc, owned));
    }
    free(mask);
    *out = m;
    return CM_OK;
fail:
    free(mask);
    fs_model_free(m);
    return rc;
#undef TRY
}
