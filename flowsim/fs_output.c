/* fs_output.c - see fs_output.h. */
#include "fs_output.h"
#include "fs_tough_save.h"
#include "fs_restart.h"
#include "fs_production.h"
#include "common/fsutil.h"
#include "common/json.h"
#include "common/status.h"
#include "common/version.h"
#include "exchange/header.h"
#include "exchange/mesh.h"
#include "exchange/series.h"
#include "exchange/summary.h"
#include "exchange/xdmf.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_ERR 16

struct fs_output {
    const fs_model *m;
    char dir[1024], results[1100], restart[1100], summary[1100];
    ex_series_writer *ser;
    FILE *hist, *steps;
    char hist_tmp[1200], steps_tmp[1200], hist_path[1100], steps_path[1100];
    long n_out;
    cm_io io;             /* the program's options for every file written (common/fsutil.h) */
    double io_s;
    double *buf;
    int32_t *ibuf;
    struct { char name[64]; double l2, linf; } err[MAX_ERR];
    int n_err;
    fs_production *prod;  /* production account, from the first state written (fs_production.h) */
};

const fs_production *fs_output_production(const fs_output *o) { return o->prod; }

static int prod_start(fs_output *o, fs_sim *s)
{
    return o->prod ? CM_OK : fs_production_create(s, &o->prod);
}

double fs_output_io_s(const fs_output *o) { return o->io_s; }

int fs_output_add_error(fs_output *o, const char *name, double l2, double linf)
{
    if (o->n_err == MAX_ERR) CM_FAIL(CM_ERR_INTERNAL, "too many error norms");
    snprintf(o->err[o->n_err].name, sizeof o->err[0].name, "%s", name);
    o->err[o->n_err].l2 = l2;
    o->err[o->n_err].linf = linf;
    o->n_err++;
    return CM_OK;
}

void fs_output_free(fs_output *o)
{
    if (!o) return;
    ex_series_writer_abort(o->ser);
    if (o->hist) { fclose(o->hist); cm_atomic_abort(o->hist_tmp); }
    if (o->steps) { fclose(o->steps); cm_atomic_abort(o->steps_tmp); }
    free(o->buf);
    free(o->ibuf);
    fs_production_free(o->prod);
    free(o);
}

static int to_ex_mesh(const cm_mesh *cm, ex_mesh *em)
{
    int nn = cm_mesh_n_nodes(cm), nc = cm_mesh_n_cells(cm), npc = cm_mesh_nodes_per_cell(cm);
    CM_TRY(ex_mesh_alloc(em, nn, nc, npc, 1));
    memcpy(em->nodes, cm_mesh_nodes(cm), sizeof(double) * 3 * (size_t)nn);
    const int *cn = cm_mesh_cell_nodes(cm);
    for (long i = 0; i < (long)nc * npc; i++) em->cells[i] = cn[i];
    memcpy(em->centers, cm_mesh_centers(cm), sizeof(double) * 3 * (size_t)nc);
    return CM_OK;
}

void fs_output_history_header(FILE *hist, FILE *steps, const fs_model *m)
{
    fprintf(hist, "time_s");
    for (int i = 0; i < m->n_mon; i++) {
        const char *nm = m->mon[i].name;
        fprintf(hist, ",%s_pressure_gas_pa,%s_pressure_aqueous_pa", nm, nm);
        if (m->heat) fprintf(hist, ",%s_temperature_k", nm);
        fprintf(hist, ",%s_sat_aqueous,%s_sat_gas", nm, nm);
        if (m->hydrate) fprintf(hist, ",%s_sat_hydrate", nm);
        if (m->ice) fprintf(hist, ",%s_sat_ice", nm);
        fprintf(hist, ",%s_state", nm);
    }
    if (fs_production_reported(m)) fs_production_csv_header(m, hist);
    fprintf(hist, "\n");
    fprintf(steps, "step,time_s,dt_s,newton_total,cuts_total,switches_total\n");
}

void fs_output_history_monitor(FILE *hist, const fs_model *m, const fs_sec *v, int state)
{
    fprintf(hist, ",%.10g,%.10g", v->p_g, v->p_a);
    if (m->heat) fprintf(hist, ",%.10g", v->t);
    fprintf(hist, ",%.8g,%.8g", v->s[FS_A], v->s[FS_G]);
    if (m->hydrate) fprintf(hist, ",%.8g", v->s[FS_H]);
    if (m->ice) fprintf(hist, ",%.8g", v->s[FS_I]);
    fprintf(hist, ",%s", fs_state_name(fs_state_reported(m, state, v)));
}

int fs_output_create(const fs_model *m, const char *dir, const cm_io *io, fs_output **out)
{
    *out = NULL;
    CM_TRY(cm_mkdir_p(dir));
    fs_output *o = calloc(1, sizeof *o);
    if (!o) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    o->m = m;
    o->io = io ? *io : (cm_io){1, NULL};
    snprintf(o->dir, sizeof o->dir, "%s", dir);
    snprintf(o->results, sizeof o->results, "%s/results.h5", dir);
    snprintf(o->restart, sizeof o->restart, "%s/restart.h5", dir);
    snprintf(o->summary, sizeof o->summary, "%s/summary.json", dir);
    snprintf(o->hist_path, sizeof o->hist_path, "%s/history.csv", dir);
    snprintf(o->steps_path, sizeof o->steps_path, "%s/steps.csv", dir);
    o->buf = malloc(sizeof(double) * (size_t)m->n_cells);
    o->ibuf = malloc(sizeof(int32_t) * (size_t)m->n_cells);
    if (!o->buf || !o->ibuf) { fs_output_free(o); CM_FAIL(CM_ERR_NOMEM, "out of memory"); }
    ex_header h;
    ex_header_init(&h, EX_KIND_RESULTS);
    snprintf(h.producer, sizeof h.producer, "flowsim %s", HBSIM_VERSION);
    snprintf(h.scene, sizeof h.scene, "%s", m->scene_name);
    ex_mesh em;
    memset(&em, 0, sizeof em);
    int rc = to_ex_mesh(m->mesh, &em);
    if (!rc) rc = ex_series_writer_create(o->results, &h, &em, &o->io, &o->ser);
    ex_mesh_free(&em);
    if (rc) { fs_output_free(o); return rc; }
    /* history and step logs: written under temporary names, renamed at the end */
    cm_atomic_tmpname(o->hist_path, o->hist_tmp, sizeof o->hist_tmp);
    cm_atomic_tmpname(o->steps_path, o->steps_tmp, sizeof o->steps_tmp);
    o->hist = fopen(o->hist_tmp, "w");
    o->steps = fopen(o->steps_tmp, "w");
    if (!o->hist || !o->steps) { fs_output_free(o); CM_FAIL(CM_ERR_IO, "cannot create logs in %s", dir); }
    fs_output_history_header(o->hist, o->steps, m);
    *out = o;
    return CM_OK;
}

static void hist_row(fs_output *o, fs_sim *s)
{
    const fs_model *m = o->m;
    fprintf(o->hist, "%.10g", fs_sim_time(s));
    for (int i = 0; i < m->n_mon; i++)
        fs_output_history_monitor(o->hist, m, fs_sim_sec(s, m->mon[i].cell), fs_sim_cell_state(s, m->mon[i].cell));
    if (fs_production_reported(m)) fs_production_csv_row(o->prod, o->hist);
    fprintf(o->hist, "\n");
}

int fs_output_step(fs_output *o, fs_sim *s)
{
    const fs_counters *k = fs_sim_counters(s);
    CM_TRY(prod_start(o, s));
    fs_production_step(o->prod, s);
    hist_row(o, s);
    fprintf(o->steps, "%ld,%.10g,%.6g,%ld,%ld,%ld\n", k->steps, fs_sim_time(s), fs_sim_dt_last(s), k->newton, k->cuts,
            k->switches);
    return CM_OK;
}

#define PUT(name, expr) do { for (int c = 0; c < n; c++) { const fs_sec *v = fs_sim_sec(s, c); (void)v; o->buf[c] = (expr); } \
    CM_TRY(ex_series_writer_put(o->ser, name, o->buf, n)); } while (0)

int fs_output_fields(fs_output *o, fs_sim *s)
{
    double t0 = cm_wall_s();
    const fs_model *m = o->m;
    int n = m->n_cells;
    CM_TRY(prod_start(o, s));
    CM_TRY(ex_series_writer_begin_step(o->ser, o->n_out++, fs_sim_time(s), fs_sim_dt(s)));
    PUT("pressure_gas", v->p_g);
    PUT("pressure_aqueous", v->p_a);
    if (m->heat) PUT("temperature", v->t);
    PUT("sat_aqueous", v->s[FS_A]);
    PUT("sat_gas", v->s[FS_G]);
    if (m->hydrate) PUT("sat_hydrate", v->s[FS_H]);
    if (m->ice) PUT("sat_ice", v->s[FS_I]);
    PUT("porosity", v->phi);
    PUT("mass_fraction_methane_aqueous", v->x_ma);
    if (m->salt) PUT("salt_mass_fraction", v->x_s);
    PUT("density_aqueous", v->rho[FS_A]);
    PUT("density_gas", v->rho[FS_G]);
    for (int c = 0; c < n; c++) o->ibuf[c] = fs_state_reported(m, fs_sim_cell_state(s, c), fs_sim_sec(s, c));
    CM_TRY(ex_series_writer_put_int(o->ser, "phase_state", o->ibuf, n));
    CM_TRY(ex_series_writer_publish(o->ser));
    if (m->element_table) {
        char dir[1100], path[1200];
        snprintf(dir, sizeof dir, "%s/element_table", o->dir);
        CM_TRY(cm_mkdir_p(dir));
        snprintf(path, sizeof path, "%s/elements_%04ld.csv", dir, o->n_out - 1);
        CM_TRY(fs_tough_element_table_write(s, path, &o->io));
    }
    o->io_s += cm_wall_s() - t0;
    return CM_OK;
}

/* summary.json's run members (fs_output.h); the MPI flavour's rank 0 writes the same */
void fs_output_summary_run(cm_json *j, const fs_model *m, const fs_sim *s, double wall_total_s, double io_s)
{
    const fs_counters *k = fs_sim_counters(s);
    cm_json_str(j, "version", HBSIM_VERSION);
    cm_json_str(j, "scene", m->scene_name);
    cm_json_begin_object(j, "wall_s");
    cm_json_num(j, "total", wall_total_s);
    cm_json_num(j, "flow", k->wall_newton_s);
    cm_json_num(j, "io", io_s);
    cm_json_num(j, "jacobian", k->wall_jacobian_s);
    cm_json_num(j, "linear_solve", k->wall_linear_s);
    cm_json_end_object(j);
    cm_json_begin_object(j, "counts");
    cm_json_int(j, "steps", k->steps);
    cm_json_int(j, "newton_iterations", k->newton);
    cm_json_int(j, "dt_cuts", k->cuts);
    cm_json_int(j, "phase_switches", k->switches);
    cm_json_int(j, "oscillation_locks", k->oscillation_locks);
    cm_json_int(j, "cells", m->n_cells);
    cm_json_end_object(j);
    cm_json_begin_object(j, "balance_rel");
    for (int q = 0; q < m->neq; q++) cm_json_num(j, fs_equation_name(m, q), k->balance_step_worst[q]);
    cm_json_end_object(j);
    cm_json_begin_object(j, "balance_cumulative_rel");
    for (int q = 0; q < m->neq; q++) cm_json_num(j, fs_equation_name(m, q), k->balance_cum[q]);
    cm_json_end_object(j);
}

void fs_output_monitor_json(cm_json *j, const fs_model *m, int i, const fs_sec *v, int state)
{
    const char *nm = m->mon[i].name;
    char key[160];
    snprintf(key, sizeof key, "%s_pressure_gas_pa", nm); cm_json_num(j, key, v->p_g);
    if (m->heat) { snprintf(key, sizeof key, "%s_temperature_k", nm); cm_json_num(j, key, v->t); }
    if (m->hydrate) { snprintf(key, sizeof key, "%s_sat_hydrate", nm); cm_json_num(j, key, v->s[FS_H]); }
    if (m->ice) { snprintf(key, sizeof key, "%s_sat_ice", nm); cm_json_num(j, key, v->s[FS_I]); }
    if (m->salt) { snprintf(key, sizeof key, "%s_x_salt", nm); cm_json_num(j, key, v->x_s); }
    snprintf(key, sizeof key, "%s_state", nm);
    cm_json_str(j, key, fs_state_name(fs_state_reported(m, state, v)));
}

int fs_output_finish(fs_output *o, fs_sim *s, int rc_run, const char *msg, double wall_total)
{
    double t0 = cm_wall_s();
    const fs_model *m = o->m;
    int rc = ex_series_writer_close(o->ser);
    o->ser = NULL;
    if (rc) return rc;
    char xmf[1200];
    rc = ex_xdmf_write_results(o->results, xmf, sizeof xmf, &o->io);
    if (rc) return rc;
    /* after a failure the simulation holds its last accepted state: keep it */
    CM_TRY(fs_restart_write(o->restart, s, &o->io));
    if (m->tough_save) {
        char save[1100];
        snprintf(save, sizeof save, "%s/SAVE", o->dir);
        CM_TRY(fs_tough_save_write(s, save, &o->io));
    }
    int e1 = fclose(o->hist), e2 = fclose(o->steps);
    o->hist = o->steps = NULL;
    if (e1 || e2) CM_FAIL(CM_ERR_IO, "cannot write the logs in %s", o->dir);
    CM_TRY(cm_atomic_commit(o->hist_tmp, o->hist_path, &o->io));
    CM_TRY(cm_atomic_commit(o->steps_tmp, o->steps_path, &o->io));
    o->io_s += cm_wall_s() - t0;
    /* summary.json */
    cm_json *j;
    CM_TRY(cm_json_create(&j));
    ex_summary_begin_run(j, "flowsim", rc_run, msg); /* the keys: exchange/summary.c's schema */
    fs_output_summary_run(j, m, s, wall_total, o->io_s);
    if (o->n_err) {
        cm_json_begin_object(j, "error");
        for (int i = 0; i < o->n_err; i++) {
            cm_json_begin_object(j, o->err[i].name);
            cm_json_num(j, "l2_rel", o->err[i].l2);
            cm_json_num(j, "linf_rel", o->err[i].linf);
            cm_json_end_object(j);
        }
        cm_json_end_object(j);
    }
    cm_json_begin_object(j, "results");
    cm_json_num(j, "time_final_s", fs_sim_time(s));
    for (int i = 0; i < m->n_mon; i++)
        fs_output_monitor_json(j, m, i, fs_sim_sec(s, m->mon[i].cell), fs_sim_cell_state(s, m->mon[i].cell));
    cm_json_end_object(j);
    if (o->prod) fs_production_json(o->prod, j);
    rc = ex_summary_publish(j, o->summary, &o->io);
    cm_json_free(j);
    return rc;
}
