/* cp_config.c - the coupler's scene keys (see cp_config.h). */
#include "coupler/cp_config.h"
#include "common/mesh.h"
#include "common/mesh_file.h"
#include "common/status.h"
#include "common/version.h"
#include "exchange/mesh.h"
#include "exchange/summary.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char *const schemes[] = {"time-step", "iterative", "jacobian", NULL};

const char *cp_scheme_name(cp_scheme s) { return schemes[s]; }

int cp_scheme_parse(const char *s, cp_scheme *out)
{
    for (int i = 0; schemes[i]; i++)
        if (!strcmp(s, schemes[i])) { *out = (cp_scheme)i; return CM_OK; }
    CM_FAIL(CM_ERR_INPUT, "unknown scheme '%s': expected time-step, iterative or jacobian", s);
}

static const char *const workers_names[] = {"spawn", "persistent", NULL};

const char *cp_workers_name(cp_workers w) { return workers_names[w]; }

int cp_workers_parse(const char *s, cp_workers *out)
{
    for (int i = 0; workers_names[i]; i++)
        if (!strcmp(s, workers_names[i])) { *out = (cp_workers)i; return CM_OK; }
    CM_FAIL(CM_ERR_INPUT, "unknown workers mode '%s': expected spawn or persistent", s);
}

static int get_time(const cm_section *s, const char *base, int required, double def, double *out)
{
    char ks[64], kd[64];
    snprintf(ks, sizeof ks, "%s_s", base);
    snprintf(kd, sizeof kd, "%s_d", base);
    if (s && cm_section_has(s, kd)) {
        CM_TRY(cm_get_double(s, kd, &CM_R_TIME_D, out));
        *out *= 86400.0;
        return CM_OK;
    }
    if (required || (s && cm_section_has(s, ks))) return cm_get_double(s, ks, &CM_R_TIME_S, out);
    *out = def;
    return CM_OK;
}

static void self_dir(char *buf, size_t n)
{
    ssize_t l = readlink("/proc/self/exe", buf, n - 1);
    if (l <= 0) { snprintf(buf, n, "."); return; }
    buf[l] = 0;
    char *sl = strrchr(buf, '/');
    if (sl) *sl = 0;
}

/* ranks_mech = N (0: the serial mechsim) and mpi_bin_dir (BIN_DIR-mpi): the mechanics worker
 * is `mpiexec -n N MPI_BIN_DIR/mechsim serve` (mechsim/mpi_serve.h), which needs persistent
 * workers, that program and mpiexec on PATH; CM_ERR_INPUT naming the key otherwise.
 * ranks_flow = N likewise for `mpiexec -n N MPI_BIN_DIR/flowsim serve SCENE`
 * (flowsim/mpi_serve.h; whole steps: not with granularity = newton). */
static int mpi_mech(const cm_section *cs, cp_config *c)
{
    long v;
    const char *md;
    CM_TRY(cm_get_int_opt(cs, "ranks_mech", 0, 1024, 0, &v));
    c->ranks_mech = (int)v;
    CM_TRY(cm_get_int_opt(cs, "ranks_flow", 0, 1024, 0, &v));
    c->ranks_flow = (int)v;
    CM_TRY(cm_get_string_opt(cs, "mpi_bin_dir", "", &md));
    const char *key = c->ranks_mech ? "ranks_mech" : "ranks_flow";
    if (!c->ranks_mech && !c->ranks_flow) return CM_OK;
    if (c->ranks_flow && c->newton_granular)
        return cm_section_error(cs, "ranks_flow", "the MPI flow worker takes whole steps: not with granularity = newton");
    if (c->workers != CP_WORKERS_PERSISTENT && (cm_section_has(cs, "workers") || getenv("HBSIM_CP_WORKERS")))
        return cm_section_error(cs, key, "MPI workers need workers = persistent (a PETSc start costs ~0.4 s a call)");
    c->workers = CP_WORKERS_PERSISTENT;
    int n = snprintf(c->mpi_mechsim, sizeof c->mpi_mechsim, "%s%s/mechsim", *md ? md : c->bin_dir, *md ? "" : "-mpi");
    if (c->ranks_mech && (n < 0 || (size_t)n >= sizeof c->mpi_mechsim || access(c->mpi_mechsim, X_OK) != 0))
        return cm_section_error(cs, "ranks_mech", "no MPI flavour of mechsim at %s (build it with `make mpi`, set "
                                "mpi_bin_dir, or ranks_mech = 0)", c->mpi_mechsim);
    n = snprintf(c->mpi_flowsim, sizeof c->mpi_flowsim, "%s%s/flowsim", *md ? md : c->bin_dir, *md ? "" : "-mpi");
    if (c->ranks_flow && (n < 0 || (size_t)n >= sizeof c->mpi_flowsim || access(c->mpi_flowsim, X_OK) != 0))
        return cm_section_error(cs, "ranks_flow", "no MPI flavour of flowsim at %s (build it with `make mpi`, set "
                                "mpi_bin_dir, or ranks_flow = 0)", c->mpi_flowsim);
    const char *path = getenv("PATH");
    for (const char *p = path ? path : ""; *p;) {
        size_t l = strcspn(p, ":");
        int k = snprintf(c->mpiexec, sizeof c->mpiexec, "%.*s/mpiexec", (int)l, p);
        if (l && k > 0 && (size_t)k < sizeof c->mpiexec && access(c->mpiexec, X_OK) == 0) return CM_OK;
        p += l + (p[l] == ':');
    }
    c->mpiexec[0] = 0;
    return cm_section_error(cs, key, "no mpiexec on PATH (install openmpi-bin, or %s = 0)", key);
}

static int write_mesh(const cm_mesh *mesh, const char *scene, const char *path)
{
    ex_mesh em;
    memset(&em, 0, sizeof em);
    int nn = cm_mesh_n_nodes(mesh), nc = cm_mesh_n_cells(mesh), npc = cm_mesh_nodes_per_cell(mesh);
    CM_TRY(ex_mesh_alloc(&em, nn, nc, npc, 1));
    memcpy(em.nodes, cm_mesh_nodes(mesh), sizeof(double) * 3 * (size_t)nn);
    const int *cn = cm_mesh_cell_nodes(mesh);
    for (size_t i = 0; i < (size_t)nc * (size_t)npc; i++) em.cells[i] = cn[i];
    memcpy(em.centers, cm_mesh_centers(mesh), sizeof(double) * 3 * (size_t)nc);
    ex_header h;
    ex_header_init(&h, EX_KIND_MESH);
    snprintf(h.producer, sizeof h.producer, "coupler %s", HBSIM_VERSION);
    snprintf(h.scene, sizeof h.scene, "%s", scene);
    int rc = ex_mesh_write(path, &h, &em, NULL);
    ex_mesh_free(&em);
    return rc;
}

/* [coupling] acceleration (and the older aitken = on | off), its depth, reuse, filter and
 * initial relaxation (coupler/cp_accel.h; defaults there). */
static int read_accel(const cm_section *cs, const char *const *onoff, cp_accel_opts *o)
{
    static const char *const kinds[] = {"none", "aitken", "anderson", "iqn-ils", NULL};
    int aitken, kind;
    CM_TRY(cm_get_choice_opt(cs, "aitken", onoff, 0, &aitken));
    CM_TRY(cm_get_choice_opt(cs, "acceleration", kinds, aitken ? CP_ACCEL_AITKEN : CP_ACCEL_NONE, &kind));
    if (cs && cm_section_has(cs, "aitken") && cm_section_has(cs, "acceleration") && aitken != (kind == CP_ACCEL_AITKEN))
        return cm_section_error(cs, "aitken", "contradicts acceleration = %s (aitken = on | off is the older "
                                              "spelling of acceleration = aitken | none: give one)", kinds[kind]);
    cp_accel_opts_default(o, (cp_accel_kind)kind);
    long v;
    CM_TRY(cm_get_double_opt(cs, "aitken_initial", &(cm_range){0.0, 1.0, 1, 0}, o->omega_init, &o->omega_init));
    CM_TRY(cm_get_int_opt(cs, "acceleration_depth", 1, 1000, o->depth, &v));
    o->depth = (int)v;
    CM_TRY(cm_get_int_opt(cs, "acceleration_reuse", 0, 1000, o->reuse, &v));
    o->reuse = (int)v;
    CM_TRY(cm_get_double_opt(cs, "acceleration_filter", &(cm_range){0.0, 1.0, 1, 1}, o->filter_eps, &o->filter_eps));
    return CM_OK;
}

int cp_config_read(const char *scene_path, int scheme_override, const char *mesh_path, cp_config *c)
{
    memset(c, 0, sizeof *c);
    c->well = -1;
    cm_scene *sc = NULL;
    cm_mesh *mesh = NULL;
    CM_TRY(cm_scene_load(scene_path, &sc));
    int rc = CM_OK;
#define TRY(e) do { if ((rc = (e)) != CM_OK) goto done; } while (0)
    TRY(cm_scene_check_types(sc));
    snprintf(c->scene_name, sizeof c->scene_name, "%s", cm_scene_name(sc));
    const cm_section *run = cm_scene_find(sc, "run");
    if (!run) { rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: missing section [run]", scene_path); goto done; }
    if (!cm_scene_find(sc, "mechanics") && !cm_scene_find(sc, "mech_material")) {
        rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT,
                             "%s: no [mech_material] section: a flow-only scene is run by `flowsim run`", scene_path);
        goto done;
    }
    double t_end, dti, dtm;
    TRY(get_time(run, "t_end", 1, 0, &t_end));
    TRY(get_time(run, "dt_init", 0, fmin(1.0, t_end), &dti));
    TRY(get_time(run, "dt_max", 0, t_end, &dtm));
    c->t_end_s = t_end;
    const cm_section *cs = cm_scene_find(sc, "coupling");
    int sch;
    TRY(cm_get_choice_opt(cs, "scheme", schemes, CP_JACOBIAN, &sch));
    c->scheme = scheme_override >= 0 ? (cp_scheme)scheme_override : (cp_scheme)sch;
    TRY(cm_get_double_opt(cs, "dt_init_s", &CM_R_TIME_S, dti, &c->dt_init_s));
    TRY(cm_get_double_opt(cs, "dt_max_s", &CM_R_TIME_S, dtm, &c->dt_max_s));
    if (c->dt_init_s > c->dt_max_s) c->dt_init_s = c->dt_max_s;
    TRY(cm_get_double_opt(cs, "dt_grow", &(cm_range){1.0, 10.0, 0, 0}, 2.0, &c->dt_grow));
    TRY(cm_get_double_opt(cs, "dt_min_s", &CM_R_TIME_S, c->dt_init_s * 1e-4, &c->dt_min_s));
    if (cs && cm_section_has(cs, "dt_list_s"))
        TRY(cm_get_doubles(cs, "dt_list_s", &CM_R_TIME_S, 1, CP_MAX_DTLIST, c->dtlist, &c->n_dtlist));
    TRY(cm_get_double_opt(cs, "tol_porosity", &CM_R_TOL_REL, 1e-6, &c->tol_phi));
    TRY(cm_get_double_opt(cs, "tol_pressure_pa", &(cm_range){1e-6, 1e9, 0, 0}, 100.0, &c->tol_p_pa));
    long v;
    TRY(cm_get_int_opt(cs, "max_iterations", 1, 1000, 30, &v)); c->max_iter = (int)v;
    TRY(cm_get_int_opt(cs, "min_iterations", 1, 1000, 2, &v)); c->min_iter = (int)v;
    TRY(cm_get_int_opt(cs, "divergence_growth", 1, 100, 2, &v)); c->div_growth = (int)v;
    static const char *const onoff[] = {"off", "on", NULL};
    TRY(read_accel(cs, onoff, &c->accel));
    static const char *const pred[] = {"constant", "linear", NULL};
    TRY(cm_get_choice_opt(cs, "predictor", pred, 0, &c->predictor_linear));
    static const char *const gran[] = {"step", "newton", NULL};
    TRY(cm_get_choice_opt(cs, "granularity", gran, 0, &c->newton_granular));
    if (c->newton_granular && c->scheme == CP_TIME_STEP)
        TRY(cm_section_error(cs, "granularity", "granularity = newton needs the iterative or jacobian scheme (the "
                                                "time-step scheme calls mechanics once a step)"));
    static const char *const keep[] = {"all", "last", NULL};
    TRY(cm_get_choice_opt(cs, "keep_exchange", keep, 0, &c->keep_last));
    static const char *const keepi[] = {"accepted", "all", NULL};
    TRY(cm_get_choice_opt(cs, "keep_iterations", keepi, 0, &c->keep_iter_all));
    TRY(cm_get_int_opt(cs, "checkpoint_steps", 0, 1000000000, 0, &c->ckpt_steps));
    TRY(cm_get_double_opt(cs, "checkpoint_interval_s", &(cm_range){0.0, 1e9, 0, 0}, 10.0, &c->ckpt_wall_s));
    static const char *const sfiles[] = {"checkpoints", "every_step", NULL};
    TRY(cm_get_choice_opt(cs, "state_files", sfiles, 0, &c->state_every_step));
    static const char *const mres[] = {"outputs", "every_step", NULL};
    TRY(cm_get_choice_opt(cs, "mech_results", mres, 0, &c->mech_results_every));
    {   /* [output] times_s | times_d (flowsim validates them: fs_model.c): the steps that
         * reach one write their mechanics results (mech_results = outputs) */
        const cm_section *os = cm_scene_find(sc, "output");
        int hs = os && cm_section_has(os, "times_s"), hd = os && cm_section_has(os, "times_d");
        c->n_out = 0;
        if (hs || hd) {
            TRY(cm_get_doubles(os, hs ? "times_s" : "times_d", hs ? &CM_R_TIME_S : &CM_R_TIME_D, 1, CP_MAX_OUT,
                               c->out_times, &c->n_out));
            if (!hs) for (int i = 0; i < c->n_out; i++) c->out_times[i] *= 86400.0;
        }
    }
    TRY(cm_get_int_opt(cs, "max_retries", 0, 50, 6, &v)); c->max_retries = (int)v;
    TRY(cm_get_double_opt(cs, "retry_cut", &(cm_range){0.0, 1.0, 1, 1}, 0.25, &c->retry_cut));
    TRY(cm_get_double_opt(cs, "call_timeout_s", &CM_R_TIME_S, 600.0, &c->timeout_s));
    TRY(cm_get_double_opt(cs, "mech_ratio", &(cm_range){0.0, 1.0, 0, 1}, 0.0, &c->mech_ratio));
    int wk;
    TRY(cm_get_choice_opt(cs, "workers", workers_names, CP_WORKERS_SPAWN, &wk));
    c->workers = (cp_workers)wk;
    {
        const char *ev = getenv("HBSIM_CP_WORKERS");
        if (ev && *ev && cp_workers_parse(ev, &c->workers) != CM_OK) {
            rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "HBSIM_CP_WORKERS=%s: expected spawn or persistent", ev);
            goto done;
        }
    }
    const char *wm, *bd;
    TRY(cm_get_string_opt(cs, "well_monitor", "WELL", &wm));
    TRY(cm_get_string_opt(cs, "bin_dir", "", &bd));
    if (*bd) snprintf(c->bin_dir, sizeof c->bin_dir, "%s", bd);
    else self_dir(c->bin_dir, sizeof c->bin_dir);
    TRY(mpi_mech(cs, c));
    if (c->min_iter > c->max_iter) { rc = cm_section_error(cs, "min_iterations", "exceeds max_iterations"); goto done; }
    {
        static const char *const owned[] = {"coupling", NULL};
        TRY(cm_scene_check_unread(sc, owned));
    }
    TRY(cm_mesh_load(sc, &mesh));
    if (!cm_mesh_has_mech_geometry(mesh)) {
        rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: [mesh] file: coupling needs a mechanics mesh (nodes "
                             "and hexahedral zones with their true corners): a TOUGH MESH gives cells and connections "
                             "only; give a corner-point grid (format = grdecl) or a gmsh mesh (format = gmsh) of the same "
                             "cells, or run flowsim alone", cm_scene_path(sc));
        goto done;
    }
    c->n_cells = cm_mesh_n_cells(mesh);
    c->n_wells = cm_scene_count(sc, "well");
    /* a [source] or a GENER file: flowsim reports the production too (exchange/summary.h) */
    if (!c->n_wells && ex_summary_scene_produces(sc)) c->n_wells = 1;
    for (int i = 0; i < cm_scene_n_sections(sc); i++) {
        const cm_section *s = cm_scene_section_at(sc, i);
        if (strcmp(cm_section_type(s), "monitor") || c->n_mon >= CP_MAX_MON) continue;
        cp_monitor *mo = &c->mon[c->n_mon];
        snprintf(mo->label, sizeof mo->label, "%s", cm_section_label(s));
        if (cm_section_has(s, "cell")) {
            TRY(cm_get_int(s, "cell", 0, c->n_cells - 1, &v));
            mo->cell = (int)v;
        } else {
            double x[3];
            int n = 0;
            TRY(cm_get_doubles(s, "cell_xyz_m", &CM_R_ANY, 3, 3, x, &n));
            mo->cell = cm_mesh_find_cell(mesh, x[0], x[1], x[2]);
            if (mo->cell < 0) { rc = cm_section_error(s, "cell_xyz_m", "no cell contains the point"); goto done; }
        }
        if (!strcmp(mo->label, wm)) c->well = c->n_mon;
        c->n_mon++;
    }
    if (c->well < 0 && c->n_mon > 0) c->well = 0;
    /* top-face nodes (settlement uniformity) */
    {
        int n[3];
        cm_mesh_dims(mesh, n);
        c->mech_dim = cm_mesh_mech_dim(mesh);
        if (!cm_mesh_is_structured(mesh)) { /* a mesh from a file: the nodes on its box's top */
            int nn = cm_mesh_n_nodes(mesh);
            unsigned char *mask = malloc((size_t)nn + 1);
            c->top_nodes = malloc(sizeof(int) * ((size_t)nn + 1));
            if (!mask || !c->top_nodes) { free(mask); rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory"); goto done; }
            cm_mesh_side_nodes(mesh, CM_FACE_ZMAX, mask);
            for (int p = 0; p < nn; p++) if (mask[p]) c->top_nodes[c->n_top_nodes++] = p;
            free(mask);
            goto top_done;
        }
        int nyn = c->mech_dim == 3 ? n[1] + 1 : 1;
        c->top_nodes = malloc(sizeof(int) * (size_t)(nyn * (n[0] + 1)));
        if (!c->top_nodes) { rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory"); goto done; }
        for (int j = 0; j < nyn; j++)
            for (int i = 0; i <= n[0]; i++) c->top_nodes[c->n_top_nodes++] = cm_mesh_node_index(mesh, i, j, n[2]);
    }
top_done:
    if (mesh_path) TRY(write_mesh(mesh, c->scene_name, mesh_path));
#undef TRY
done:
    cm_mesh_free(mesh);
    cm_scene_free(sc);
    if (rc) cp_config_free(c);
    return rc;
}

void cp_config_free(cp_config *c)
{
    free(c->top_nodes);
    c->top_nodes = NULL;
}
