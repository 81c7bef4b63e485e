/* cp_production.c - an accepted step's results and production account (see cp_production.h). */
#include "coupler/cp_production.h"
#include "common/status.h"
#include "exchange/summary.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* mechsim's history LABEL:QUANTITY (the batch file's `history` commands), NaN if none */
static double hval(const ex_summary *s, const char *label, const char *q)
{
    double v;
    return ex_summary_history(s, label, q, &v) == CM_OK ? v : NAN;
}

double cp_production_gwr(const cp_progress *p)
{
    double vw = p->mw_cum / CP_RHO_WATER_STD_KG_M3;
    return vw > 0 ? p->vp_cum / CP_RHO_CH4_STD_KG_M3 / vw : 0.0;
}

double cp_production_closure(const cp_progress *p)
{
    double r = p->ch4_init - p->ch4_final - p->vp_cum + p->ch4_in_bnd + p->ch4_in_src;
    return p->ch4_init > 0 ? r / p->ch4_init : r;
}

/* The accepted flow call's own production account added to the run's. */
static int accept_wells(cp_rundir *d, cp_progress *p, const ex_summary *parsed, const char *fs_json, long n, double dt)
{
    ex_summary *fs = NULL;
    if (!parsed) CM_TRY(ex_summary_read(fs_json, &fs)); /* production.*: required when the block is there */
    const ex_summary_values *v = ex_summary_get(parsed ? parsed : fs);
    double vp = v->methane_produced_cum_kg, mw = v->water_produced_cum_kg, vr = v->methane_released_cum_kg;
    double m0 = v->methane_total_initial_kg, m1 = v->methane_total_final_kg;
    double ib = v->methane_net_inflow_boundaries_kg, is = v->methane_net_inflow_sources_kg;
    ex_summary_free(fs);
    if (!isfinite(vp) || !isfinite(mw) || !isfinite(vr) || !isfinite(m0) || !isfinite(m1) || !isfinite(ib) ||
        !isfinite(is))
        CM_FAIL(CM_ERR_FORMAT, "%s: step %ld: the scene produces (wells or sources) but flowsim's summary has no finite "
                "production block (production.methane_produced_cum_kg, water_produced_cum_kg, "
                "methane_released_cum_kg, methane_inventory_kg)", fs_json, n);
    p->vp_cum += vp;
    p->mw_cum += mw;
    p->vr_cum += vr;
    p->q_p_last = vp / dt;
    p->q_w_last = mw / dt;
    p->q_r_last = vr / dt;
    if (isnan(p->ch4_init)) p->ch4_init = m0;
    p->ch4_final = m1;
    p->ch4_in_bnd += ib;
    p->ch4_in_src += is;
    cp_rundir_hist_add(d, ",%.10g,%.10g,%.10g,%.17g,%.10g,%.17g,%.17g,%.10g,%.4e,%.6e,%ld,%ld,%.6g", p->q_p_last,
                       p->q_w_last, p->q_r_last, p->vp_cum, p->vp_cum / CP_RHO_CH4_STD_KG_M3, p->mw_cum, p->vr_cum,
                       cp_production_gwr(p), cp_production_closure(p), p->subs_final, p->pl_ever, p->pl_well_now,
                       p->mob_wall_final);
    return CM_OK;
}

int cp_production_accept(cp_rundir *d, cp_progress *p, const cp_config *c, const cp_step_fields *f,
                         const ex_summary *ms, const ex_summary *fs, const char *ms_json, const char *fs_json, long n,
                         double t, double dt, int k, double r_phi, double r_p)
{
    /* the accepted iteration's mechsim summary (its launch read and checked it already: ms,
     * else read from its file again); one that cannot be read leaves its columns NaN */
    ex_summary *own = NULL;
    if (!ms && ex_summary_read(ms_json, &own) != CM_OK) { own = NULL; cm_error_clear(); }
    const ex_summary *mt = ms ? ms : own;
    const ex_summary_values *mv = mt ? ex_summary_get(mt) : NULL;
    double settle = mv ? mv->settlement_top_max_m : NAN;
    long plastic = mv && mv->plastic_zones_final > 0 ? mv->plastic_zones_final : 0;
    long ice_cells = 0;
    for (int q = 0; q < f->n; q++) ice_cells += f->s_ice[q] > 1e-6;
    if (ice_cells && isnan(p->ice_first)) p->ice_first = t;
    if (isfinite(settle)) p->settle_max = fmax(p->settle_max, settle);
    p->plastic_final = plastic;
    double mob = mv ? mv->shear_mobilised_max : NAN;
    if (isfinite(mob)) {
        p->mob_final = mob;
        p->mob_zone = mv->shear_mobilised_max_zone;
        p->mob_max = isnan(p->mob_max) ? mob : fmax(p->mob_max, mob);
    }
    cp_rundir_hist_add(d, "%ld,%.10g,%.8g,%.8g,%d,%.4e,%.4e", n, t, t / 86400.0, dt, k + 1, r_phi, r_p);
    for (int i = 0; i < c->n_mon; i++) {
        int q = c->mon[i].cell;
        const char *L = c->mon[i].label;
        double pr = f->s_gas[q] > 0 ? f->p_gas[q] : f->p_aq[q];
        double kk = mt ? hval(mt, L, "bulk_modulus") : NAN, cc = mt ? hval(mt, L, "cohesion") : NAN;
        cp_rundir_hist_add(d, ",%.10g,%.10g,%.10g,%.8g,%.6g,%.6g,%.6g,%.6g,%.8g,%.6e,%.8g,%.8g,%.8g", pr, f->p_aq[q],
                           f->p_eff[q], f->t[q], f->s_aq[q], f->s_gas[q], f->s_h[q], f->s_ice[q], f->phi[q],
                           mt ? hval(mt, L, "vol_strain") : NAN, kk, cc, mt ? hval(mt, L, "stress_eff_zz") : NAN);
        if (i == c->well) {
            p->p_well_min = fmin(p->p_well_min, pr);
            if (f->t[q] > 0) p->t_well_min = fmin(p->t_well_min, f->t[q]);
            p->sh_well_final = f->s_h[q];
            if (isfinite(kk)) p->k_well_min = fmin(p->k_well_min, kk);
            if (isfinite(cc)) p->c_well_min = fmin(p->c_well_min, cc);
        }
    }
    cp_rundir_hist_add(d, ",%.6e,%ld,%ld", settle, ice_cells, plastic);
    {   /* deposit mechanics (mechsim/deposit.h), where mechsim reports them */
        double sub = mv ? mv->subsidence_top_max_m : NAN;
        long ever = mv ? mv->plastic_zones_ever : -1;
        if (isfinite(sub)) { p->subs_final = sub; p->subs_max = isnan(p->subs_max) ? sub : fmax(p->subs_max, sub); }
        if (ever >= 0) {
            p->pl_ever = ever;
            p->pl_r_well = mv->plastic_radius_well_m;
            p->pl_r_top = mv->plastic_radius_layer_top_m;
        }
        if ((plastic > 0 || ever > 0) && isnan(p->pl_first)) p->pl_first = t;
        /* near the well and at its wall */
        if (mv && mv->plastic_zones_well_ever >= 0) {
            p->pl_well_now = mv->plastic_zones_well_final;
            p->pl_well_ever = mv->plastic_zones_well_ever;
            if (p->pl_well_ever > 0 && isnan(p->pl_well_first)) p->pl_well_first = t;
            p->pl_r_bore = mv->plastic_radius_bore_m;
        }
        double mw = mv ? mv->shear_mobilised_wall : NAN;
        if (isfinite(mw)) {
            p->mob_wall_final = mw;
            p->mob_wall_max = isnan(p->mob_wall_max) ? mw : fmax(p->mob_wall_max, mw);
        }
    }
    ex_summary_free(own);
    if (c->n_wells) CM_TRY(accept_wells(d, p, fs, fs_json, n, dt));
    return CM_OK;
}
