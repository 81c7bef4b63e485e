/* fs_snap.c - see fs_snap.h. The columns and the order of fs_restart.c's write_file and
 * fs_restart_read. */
#include "fs_snap.h"
#include "common/status.h"

#include <stdlib.h>
#include <string.h>

void fs_snap_free(fs_snap *sn)
{
    free(sn->pv);
    free(sn->st);
    free(sn->cr);
    memset(sn, 0, sizeof *sn);
}

int fs_snap_alloc(int n, fs_snap *o)
{
    memset(o, 0, sizeof *o);
    o->n = n;
    o->pv = malloc(sizeof(double) * (size_t)n * FS_NEQ_MAX);
    o->st = malloc(sizeof(int) * (size_t)n);
    o->cr = malloc(sizeof(double) * (size_t)n * FS_SNAP_NCR);
    if (!o->pv || !o->st || !o->cr) { fs_snap_free(o); CM_FAIL(CM_ERR_NOMEM, "out of memory"); }
    return CM_OK;
}

int fs_snap_take(fs_sim *s, fs_snap *o)
{
    int n = fs_sim_n_cells(s);
    CM_TRY(fs_snap_alloc(n, o));
    memcpy(o->pv, fs_sim_pv(s), sizeof(double) * (size_t)n * FS_NEQ_MAX);
    memcpy(o->st, fs_sim_states(s), sizeof(int) * (size_t)n);
    const fs_cellref *r = fs_sim_cellrefs(s);
    for (int c = 0; c < n; c++) {
        double *q = &o->cr[(size_t)c * FS_SNAP_NCR];
        q[0] = r[c].phi_ref; q[1] = r[c].p_ref; q[2] = r[c].t_ref; q[3] = r[c].comp_1_pa;
        q[4] = r[c].expan_1_k; q[5] = r[c].kfac_mech; q[6] = r[c].pc_scale; q[7] = r[c].use_peff;
        q[8] = r[c].t_fixed;
    }
    o->t = fs_sim_time(s);
    o->dt = fs_sim_dt(s);
    fs_sim_get_cum(s, o->cum, o->cum + FS_NEQ_MAX);
    const fs_counters *k = fs_sim_counters(s);
    o->kc[0] = k->newton; o->kc[1] = k->cuts; o->kc[2] = k->switches; o->kc[3] = k->oscillation_locks; o->kc[4] = k->steps;
    for (int q = 0; q < FS_NEQ_MAX; q++) { o->kb[q] = k->balance_step_worst[q]; o->kb[FS_NEQ_MAX + q] = k->balance_cum[q]; }
    return CM_OK;
}

int fs_snap_apply(const fs_snap *sn, fs_sim *s)
{
    int n = fs_sim_n_cells(s);
    if (sn->n != n) CM_FAIL(CM_ERR_INTERNAL, "fs_snap_apply: a state of %d cells for a simulation of %d", sn->n, n);
    memcpy(fs_sim_pv(s), sn->pv, sizeof(double) * (size_t)n * FS_NEQ_MAX);
    memcpy(fs_sim_states(s), sn->st, sizeof(int) * (size_t)n);
    fs_cellref *r = fs_sim_cellrefs(s);
    for (int c = 0; c < n; c++) {
        const double *q = &sn->cr[(size_t)c * FS_SNAP_NCR];
        r[c].phi_ref = q[0]; r[c].p_ref = q[1]; r[c].t_ref = q[2]; r[c].comp_1_pa = q[3];
        r[c].expan_1_k = q[4]; r[c].kfac_mech = q[5]; r[c].pc_scale = q[6]; r[c].use_peff = (int)q[7];
        r[c].t_fixed = q[8];
    }
    fs_sim_set_time(s, sn->t, sn->dt);
    CM_TRY(fs_sim_refresh(s));
    fs_sim_set_cum(s, sn->cum, sn->cum + FS_NEQ_MAX);
    fs_sim_set_steps(s, (long)sn->kc[4]);
    fs_counters k = *fs_sim_counters(s);
    k.newton = sn->kc[0]; k.cuts = sn->kc[1]; k.switches = sn->kc[2]; k.oscillation_locks = sn->kc[3]; k.steps = (long)sn->kc[4];
    for (int q = 0; q < FS_NEQ_MAX; q++) { k.balance_step_worst[q] = sn->kb[q]; k.balance_cum[q] = sn->kb[FS_NEQ_MAX + q]; }
    fs_sim_set_counters(s, &k);
    return CM_OK;
}
