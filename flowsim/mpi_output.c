/* mpi_output.c - the MPI flavour's output folder (see mpi_output.h). */
#include "flowsim/mpi_output.h"
#include "flowsim/fs_output.h"
#include "flowsim/fs_production.h"
#include "flowsim/fs_state.h"
#include "common/fsutil.h"
#include "common/json.h"
#include "common/status.h"
#include "common/version.h"
#include "exchange/header.h"
#include "exchange/mesh.h"
#include "exchange/series.h"
#include "exchange/summary.h"
#include "exchange/xdmf.h"

#include <hdf5.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The fields of fs_output.c's fs_output_fields, in its order; phase_state (int) after. */
enum { F_PG, F_PA, F_T, F_SA, F_SG, F_SH, F_SI, F_PHI, F_XMA, F_XS, F_RHOA, F_RHOG, F_N };
static const char *const FNAME[F_N] = {"pressure_gas", "pressure_aqueous", "temperature", "sat_aqueous", "sat_gas",
                                       "sat_hydrate", "sat_ice", "porosity", "mass_fraction_methane_aqueous",
                                       "salt_mass_fraction", "density_aqueous", "density_gas"};

static int field_on(const fs_model *m, int f)
{
    return f == F_T ? m->heat : f == F_SH ? m->hydrate : f == F_SI ? m->ice : f == F_XS ? m->salt : 1;
}

static double field_of(const fs_sec *v, int f)
{
    switch (f) {
    case F_PG: return v->p_g;
    case F_PA: return v->p_a;
    case F_T: return v->t;
    case F_SA: return v->s[FS_A];
    case F_SG: return v->s[FS_G];
    case F_SH: return v->s[FS_H];
    case F_SI: return v->s[FS_I];
    case F_PHI: return v->phi;
    case F_XMA: return v->x_ma;
    case F_XS: return v->x_s;
    case F_RHOA: return v->rho[FS_A];
    default: return v->rho[FS_G];
    }
}

struct fs_mpi_output {
    const fs_model *m;
    fs_mpi_part *p;
    char dir[1024], results[1100], summary[1100];
    char hist_path[1100], steps_path[1100], hist_tmp[1200], steps_tmp[1200];
    ex_series_writer *ser;      /* rank 0 */
    FILE *hist, *steps;         /* rank 0 */
    long n_out;
    double io_s;
    double *mon;                /* per monitor: its secondaries and state, reduced to rank 0 */
    size_t mon_per;
    fs_production *prod;        /* every rank's (the same figures: mpi_sim.h fs_mpi_sim_production) */
};

fs_production *fs_mpi_output_production(fs_mpi_output *o) { return o->prod; }

double fs_mpi_output_io_s(const fs_mpi_output *o) { return o->io_s; }

void fs_mpi_output_free(fs_mpi_output *o)
{
    if (!o) return;
    ex_series_writer_abort(o->ser);
    if (o->hist) { fclose(o->hist); cm_atomic_abort(o->hist_tmp); }
    if (o->steps) { fclose(o->steps); cm_atomic_abort(o->steps_tmp); }
    free(o->mon);
    fs_production_free(o->prod);
    free(o);
}

static int create_rank0(fs_mpi_output *o)
{
    const fs_model *m = o->m;
    CM_TRY(cm_mkdir_p(o->dir));
    ex_header h;
    ex_header_init(&h, EX_KIND_RESULTS);
    snprintf(h.producer, sizeof h.producer, "flowsim %s (MPI, %d ranks)", HBSIM_VERSION, o->p->size);
    snprintf(h.scene, sizeof h.scene, "%s", m->scene_name);
    const cm_mesh *cm = m->mesh;
    int nn = cm_mesh_n_nodes(cm), nc = cm_mesh_n_cells(cm), npc = cm_mesh_nodes_per_cell(cm);
    ex_mesh em;
    memset(&em, 0, sizeof em);
    CM_TRY(ex_mesh_alloc(&em, nn, nc, npc, 1));
    memcpy(em.nodes, cm_mesh_nodes(cm), sizeof(double) * 3 * (size_t)nn);
    const int *cn = cm_mesh_cell_nodes(cm);
    for (long i = 0; i < (long)nc * npc; i++) em.cells[i] = cn[i];
    memcpy(em.centers, cm_mesh_centers(cm), sizeof(double) * 3 * (size_t)nc);
    int rc = ex_series_writer_create(o->results, &h, &em, NULL, &o->ser);
    ex_mesh_free(&em);
    if (rc) return rc;
    CM_TRY(cm_atomic_tmpname(o->hist_path, o->hist_tmp, sizeof o->hist_tmp));
    CM_TRY(cm_atomic_tmpname(o->steps_path, o->steps_tmp, sizeof o->steps_tmp));
    o->hist = fopen(o->hist_tmp, "w");
    o->steps = fopen(o->steps_tmp, "w");
    if (!o->hist || !o->steps) CM_FAIL(CM_ERR_IO, "cannot create logs in %s", o->dir);
    /* fs_output.c's columns */
    fs_output_history_header(o->hist, o->steps, m);
    return CM_OK;
}

int fs_mpi_output_create(const fs_model *m, fs_mpi_part *p, const char *dir, fs_mpi_output **out)
{
    *out = NULL;
    fs_mpi_output *o = calloc(1, sizeof *o);
    int rc = o ? CM_OK : cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory");
    if (o) {
        o->m = m;
        o->p = p;
        snprintf(o->dir, sizeof o->dir, "%s", dir);
        cm_path_join(o->results, sizeof o->results, dir, "results.h5");
        cm_path_join(o->summary, sizeof o->summary, dir, "summary.json");
        cm_path_join(o->hist_path, sizeof o->hist_path, dir, "history.csv");
        cm_path_join(o->steps_path, sizeof o->steps_path, dir, "steps.csv");
        o->mon_per = sizeof(fs_sec) / sizeof(double) + 1;
        o->mon = calloc(o->mon_per * (size_t)(m->n_mon + 1) * 2, sizeof(double));
        if (!o->mon) rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory");
    }
    if (rc == CM_OK && p->rank == 0) rc = create_rank0(o);
    rc = cm_mpi_agree(p->comm, rc);
    if (rc) { fs_mpi_output_free(o); return rc; }
    *out = o;
    return CM_OK;
}

/* The monitors' secondaries and states on rank 0 (each owner's, summed with zeros):
 * o->mon + n_mon * mon_per holds them there. */
static void gather_monitors(fs_mpi_output *o, fs_sim *s)
{
    const fs_model *m = o->m;
    size_t per = o->mon_per, nm = (size_t)m->n_mon;
    double *mine = o->mon, *all = o->mon + per * nm;
    memset(mine, 0, sizeof(double) * per * nm);
    for (int i = 0; i < m->n_mon; i++) {
        int c = m->mon[i].cell;
        if (c < o->p->c0 || c >= o->p->c1) continue;
        memcpy(&mine[per * i], fs_sim_sec(s, c), sizeof(fs_sec));
        mine[per * i + per - 1] = fs_sim_cell_state(s, c);
    }
    if (nm) MPI_Reduce(mine, all, (int)(per * nm), MPI_DOUBLE, MPI_SUM, 0, o->p->comm);
}

static const fs_sec *mon_sec(const fs_mpi_output *o, int i, int *st)
{
    const double *v = o->mon + o->mon_per * ((size_t)o->m->n_mon + i);
    *st = (int)v[o->mon_per - 1];
    return (const fs_sec *)v;
}

int fs_mpi_output_step(fs_mpi_output *o, fs_sim *s, double dt_last)
{
    const fs_model *m = o->m;
    gather_monitors(o, s);
    if (o->p->rank != 0) return CM_OK;
    fprintf(o->hist, "%.10g", fs_sim_time(s));
    for (int i = 0; i < m->n_mon; i++) {
        int st;
        const fs_sec *v = mon_sec(o, i, &st);
        fs_output_history_monitor(o->hist, m, v, st);
    }
    if (fs_production_reported(m) && o->prod) fs_production_csv_row(o->prod, o->hist);
    fprintf(o->hist, "\n");
    const fs_counters *k = fs_sim_counters(s);
    fprintf(o->steps, "%ld,%.10g,%.6g,%ld,%ld,%ld\n", k->steps, fs_sim_time(s), dt_last, k->newton, k->cuts,
            k->switches);
    return CM_OK;
}

/* Collective write of rows [r0, r0 + nr) of dataset name. */
static int put_rows(hid_t f, const char *file, const char *name, hid_t mtype, const void *v, int r0, int nr)
{
    hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
    if (d < 0) CM_FAIL(CM_ERR_IO, "cannot write %s: no dataset %s in the laid-out step", file, name);
    hid_t fs = H5Dget_space(d);
    hsize_t start[1] = {(hsize_t)r0}, count[1] = {(hsize_t)nr};
    herr_t e = fs >= 0 ? H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, count, NULL) : -1;
    hid_t ms = H5Screate_simple(1, count, NULL);
    if (nr == 0) { H5Sselect_none(fs); H5Sselect_none(ms); }
    hid_t x = H5Pcreate(H5P_DATASET_XFER);
    if (e >= 0) e = H5Pset_dxpl_mpio(x, H5FD_MPIO_COLLECTIVE);
    if (e >= 0) e = H5Dwrite(d, mtype, ms, fs, x, v);
    H5Pclose(x);
    H5Sclose(ms);
    if (fs >= 0) H5Sclose(fs);
    H5Dclose(d);
    if (e < 0) CM_FAIL(CM_ERR_IO, "cannot write %s: collective write of %s failed", file, name);
    return CM_OK;
}

/* Rank 0: the step laid out by the exchange library, every value 0, committed. */
static int layout_step(fs_mpi_output *o, fs_sim *s, double *zero, int32_t *izero)
{
    const fs_model *m = o->m;
    int n = m->n_cells;
    CM_TRY(ex_series_writer_begin_step(o->ser, o->n_out, fs_sim_time(s), fs_sim_dt(s)));
    for (int f = 0; f < F_N; f++)
        if (field_on(m, f)) CM_TRY(ex_series_writer_put(o->ser, FNAME[f], zero, n));
    CM_TRY(ex_series_writer_put_int(o->ser, "phase_state", izero, n));
    return ex_series_writer_publish(o->ser);
}

int fs_mpi_output_fields(fs_mpi_output *o, fs_sim *s)
{
    double t0 = cm_wall_s();
    const fs_model *m = o->m;
    fs_mpi_part *p = o->p;
    /* the account starts at the first state written, as fs_output.c's: the initial state,
     * which every rank holds whole (fs_sim_init on every rank) */
    if (!o->prod) CM_TRY(cm_mpi_agree(p->comm, fs_production_create(s, &o->prod)));
    int nl = p->c1 - p->c0;
    double *buf = malloc(sizeof(double) * (size_t)(p->rank == 0 ? m->n_cells : nl + 1));
    int32_t *ibuf = calloc((size_t)(p->rank == 0 ? m->n_cells : nl + 1), sizeof(int32_t));
    int rc = buf && ibuf ? CM_OK : cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory");
    if (rc == CM_OK && p->rank == 0) {
        memset(buf, 0, sizeof(double) * (size_t)m->n_cells);
        rc = layout_step(o, s, buf, ibuf);
    }
    rc = cm_mpi_agree(p->comm, rc);
    if (rc) { free(buf); free(ibuf); return rc; }
    hid_t fa = H5Pcreate(H5P_FILE_ACCESS);
    if (H5Pset_fapl_mpio(fa, p->comm, MPI_INFO_NULL) < 0) rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_IO, "HDF5: no MPI-IO driver");
    rc = cm_mpi_agree(p->comm, rc);
    hid_t f = rc ? -1 : H5Fopen(o->results, H5F_ACC_RDWR, fa);
    H5Pclose(fa);
    int bad = f < 0;
    MPI_Allreduce(MPI_IN_PLACE, &bad, 1, MPI_INT, MPI_MAX, p->comm);
    if (bad) {
        if (f >= 0) H5Fclose(f);
        free(buf); free(ibuf);
        return rc ? rc : cm_error_set_at(__FILE__, __LINE__, CM_ERR_IO, "cannot open %s with the MPI-IO driver", o->results);
    }
    char name[160];
    for (int k = 0; k < F_N; k++) {   /* every rank makes every call, in the same order */
        if (!field_on(m, k)) continue;
        for (int c = p->c0; c < p->c1; c++) buf[c - p->c0] = field_of(fs_sim_sec(s, c), k);
        snprintf(name, sizeof name, "/steps/%06ld/cell/%s", o->n_out, FNAME[k]);
        int r1 = put_rows(f, o->results, name, H5T_NATIVE_DOUBLE, buf, p->c0, nl);
        if (rc == CM_OK) rc = r1;
    }
    for (int c = p->c0; c < p->c1; c++) ibuf[c - p->c0] = fs_state_reported(m, fs_sim_cell_state(s, c), fs_sim_sec(s, c));
    snprintf(name, sizeof name, "/steps/%06ld/cell/phase_state", o->n_out);
    int r2 = put_rows(f, o->results, name, H5T_NATIVE_INT32, ibuf, p->c0, nl);
    if (rc == CM_OK) rc = r2;
    if (H5Fclose(f) < 0 && rc == CM_OK) rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_IO, "cannot write %s: closing it failed", o->results);
    free(buf);
    free(ibuf);
    o->n_out++;
    o->io_s += cm_wall_s() - t0;
    return cm_mpi_agree(p->comm, rc);
}

static int summary_rank0(fs_mpi_output *o, fs_sim *s, int rc_run, const char *msg, double wall_total)
{
    const fs_model *m = o->m;
    cm_json *j;
    CM_TRY(cm_json_create(&j));
    ex_summary_begin_run(j, "flowsim", rc_run, msg);
    fs_output_summary_run(j, m, s, wall_total, o->io_s);
    cm_json_begin_object(j, "results");
    cm_json_num(j, "time_final_s", fs_sim_time(s));
    for (int i = 0; i < m->n_mon; i++) {
        int st;
        const fs_sec *v = mon_sec(o, i, &st);
        fs_output_monitor_json(j, m, i, v, st);
    }
    cm_json_end_object(j);
    if (o->prod) fs_production_json(o->prod, j);
    int rc = ex_summary_publish(j, o->summary, NULL);
    cm_json_free(j);
    return rc;
}

int fs_mpi_output_finish(fs_mpi_output *o, fs_sim *s, int rc_run, const char *msg, double wall_total)
{
    double t0 = cm_wall_s();
    gather_monitors(o, s);
    int rc = CM_OK;
    if (o->p->rank == 0) {
        rc = ex_series_writer_close(o->ser);
        o->ser = NULL;
        if (rc == CM_OK) rc = ex_xdmf_write_results(o->results, NULL, 0, NULL);
        int e1 = fclose(o->hist), e2 = fclose(o->steps);
        o->hist = o->steps = NULL;
        if (rc == CM_OK && (e1 || e2)) rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_IO, "cannot write the logs in %s", o->dir);
        if (rc == CM_OK) rc = cm_atomic_commit(o->hist_tmp, o->hist_path, NULL);
        if (rc == CM_OK) rc = cm_atomic_commit(o->steps_tmp, o->steps_path, NULL);
        o->io_s += cm_wall_s() - t0;
        if (rc == CM_OK) rc = summary_rank0(o, s, rc_run, msg, wall_total);
    }
    return cm_mpi_agree(o->p->comm, rc);
}
