/* cp_summary.c - the coupler's summary.json (see cp_summary.h). */
#include "coupler/cp_summary.h"
#include "coupler/cp_production.h"
#include "common/json.h"
#include "common/status.h"
#include "common/version.h"

#include <math.h>

static void put_wall(cm_json *j, const cp_summary_in *in)
{
    const cp_progress *p = in->p;
    cm_json_begin_object(j, "wall_s");
    cm_json_num(j, "total", p->w_total);
    cm_json_num(j, "flow", p->w_flow);
    cm_json_num(j, "mech", p->w_mech);
    cm_json_num(j, "io", p->w_io);
    cm_json_num(j, "spawn", p->w_spawn);
    cm_json_num(j, "io_overlapped", p->w_overlap);
    cm_json_num(j, "other_overlapped", p->w_overlap_other);
    cm_json_num(j, "other", p->w_other);
    cm_json_str(j, "split", "flow: flowsim's Newton iterations; mech: mechsim's solves; io: file reads and writes "
                "waited on: the coupler's (exchange files read and validated, batch files, history, progress, "
                "an accepted step's commit when the loop waited for it) and the children's own (the flow state "
                "read, written and read back, restore's read of the SAV with its model's copy, save, exchange "
                "and results files); other: the rest of the children's wall time outside Newton and solves (a "
                "simulation's set-up and start state, the secondaries outside Newton, the received block "
                "applied and the reply's built, the production account) and the coupler's work on each call "
                "in memory (frames encoded, decoded and checked, summaries parsed and checked), and a persistent "
                "worker's own (its line parsed, its frame decoded, its summary and frame built); spawn: see "
                "spawn_method; io_overlapped (not part of total): the coupler's file work done on its own thread "
                "while the loop went on (an accepted step's exchange files, the summaries kept in logs/, history "
                "row, hashes and commit, during the next step's calls), which the loop did not wait on");
    cm_json_str(j, "spawn_method", in->cfg->workers == CP_WORKERS_PERSISTENT
                ? "per call: round trip seen by the coupler minus the worker's own time on the call (its reply "
                  "`ok T_S`: the line parsed, the frame decoded, the call, its summary and frame built, of which what "
                  "lies outside the summary's wall_s counts as other): the command and the reply over the socket "
                  "and the wake-ups; a worker's start and scene load fall into its first call; an MPI worker "
                  "replies `ok` without T_S: all but its summary's wall_s is spawn"
                : "per call: child wall time seen by the coupler minus the child's own "
                  "reported wall_s (process start, dynamic linking, exit, reaping)");
    cm_json_end_object(j);
}

/* sums over the accepted steps of each flowsim call's own account (fs_production.h) */
static void put_production(cm_json *j, const cp_progress *p)
{
    cm_json_num(j, "methane_produced_cum_kg", p->vp_cum);
    cm_json_num(j, "methane_produced_cum_std_m3", p->vp_cum / CP_RHO_CH4_STD_KG_M3);
    cm_json_num(j, "water_produced_cum_kg", p->mw_cum);
    cm_json_num(j, "methane_released_cum_kg", p->vr_cum);
    cm_json_num(j, "gas_water_ratio_final", cp_production_gwr(p));
    cm_json_num(j, "methane_rate_final_kg_s", p->q_p_last);
    cm_json_num(j, "water_rate_final_kg_s", p->q_w_last);
    cm_json_num(j, "methane_release_rate_final_kg_s", p->q_r_last);
    cm_json_begin_object(j, "methane_inventory_kg");
    cm_json_num(j, "total_initial", p->ch4_init);
    cm_json_num(j, "total_final", p->ch4_final);
    cm_json_num(j, "produced_wells", p->vp_cum);
    cm_json_num(j, "net_inflow_boundaries", p->ch4_in_bnd);
    cm_json_num(j, "net_inflow_sources", p->ch4_in_src);
    cm_json_num(j, "closure_rel", cp_production_closure(p));
    cm_json_end_object(j);
}

static void put_results(cm_json *j, const cp_summary_in *in)
{
    const cp_progress *p = in->p;
    long yielded = in->plastic_zones_ever;
    cm_json_begin_object(j, "results");
    cm_json_num(j, "settlement_top_max_m", isfinite(in->settle_max_m) ? in->settle_max_m : p->settle_max);
    cm_json_num(j, "settlement_top_min_m", in->settle_min_m);
    cm_json_num(j, "settlement_top_mean_m", in->settle_mean_m);
    cm_json_num(j, "settlement_top_history_max_m", p->settle_max);
    cm_json_num(j, "well_pressure_min_pa", p->p_well_min);
    cm_json_num(j, "well_temperature_min_k", p->t_well_min);
    if (isnan(p->ice_first)) cm_json_null(j, "ice_first_time_s");
    else cm_json_num(j, "ice_first_time_s", p->ice_first);
    cm_json_num(j, "hydrate_saturation_well_final", p->sh_well_final);
    cm_json_num(j, "bulk_modulus_well_min_pa", p->k_well_min);
    cm_json_num(j, "cohesion_well_min_pa", p->c_well_min);
    cm_json_int(j, "plastic_zones_final", p->plastic_final);
    if (yielded >= 0) cm_json_int(j, "plastic_zones_ever", yielded);
    /* distance to shear failure (1 = on the Mohr-Coulomb surface): mechsim's largest
     * mobilised strength of the last accepted step, and the largest over the run */
    if (isnan(p->mob_final)) cm_json_null(j, "shear_mobilised_final");
    else cm_json_num(j, "shear_mobilised_final", p->mob_final);
    if (isnan(p->mob_max)) cm_json_null(j, "shear_mobilised_max");
    else cm_json_num(j, "shear_mobilised_max", p->mob_max);
    if (p->mob_zone >= 0) cm_json_int(j, "shear_mobilised_final_zone", p->mob_zone);
    /* deposit mechanics of the last accepted step (mechsim/deposit.h) */
    if (isfinite(p->subs_final)) {
        cm_json_num(j, "subsidence_top_max_m", p->subs_final);
        cm_json_num(j, "subsidence_top_history_max_m", p->subs_max);
    }
    if (p->pl_ever >= 0) {
        if (yielded < 0) cm_json_int(j, "plastic_zones_ever", p->pl_ever);
        cm_json_num(j, "plastic_radius_well_m", p->pl_r_well);
        cm_json_num(j, "plastic_radius_layer_top_m", p->pl_r_top);
    }
    if (isnan(p->pl_first)) cm_json_null(j, "plastic_first_time_s");
    else cm_json_num(j, "plastic_first_time_s", p->pl_first);
    /* near the well (mechsim/deposit.h): the well's z range, and the well-bore wall */
    if (p->pl_well_ever >= 0) {
        cm_json_int(j, "plastic_zones_well_final", p->pl_well_now);
        cm_json_int(j, "plastic_zones_well_ever", p->pl_well_ever);
        if (!isnan(p->pl_r_bore)) cm_json_num(j, "plastic_radius_bore_m", p->pl_r_bore);
        if (isnan(p->pl_well_first)) cm_json_null(j, "plastic_well_first_time_s");
        else cm_json_num(j, "plastic_well_first_time_s", p->pl_well_first);
    }
    if (!isnan(p->mob_wall_max)) {
        cm_json_num(j, "shear_mobilised_wall_final", p->mob_wall_final);
        cm_json_num(j, "shear_mobilised_wall_max", p->mob_wall_max);
    }
    if (in->cfg->n_wells) put_production(j, p);
    cm_json_end_object(j);
}

int cp_summary_write(const char *path, const cp_summary_in *in)
{
    const cp_progress *p = in->p;
    const cp_config *c = in->cfg;
    cm_json *j;
    CM_TRY(cm_json_create(&j));
    cm_json_begin_object(j, NULL);
    cm_json_str(j, "program", "coupler");
    cm_json_str(j, "version", HBSIM_VERSION);
    cm_json_str(j, "scene", c->scene_name);
    cm_json_str(j, "scheme", cp_scheme_name(c->scheme));
    cm_json_str(j, "workers", cp_workers_name(c->workers));
    cm_json_int(j, "worker_starts", in->worker_starts);
    cm_json_int(j, "worker_sav_saves", in->worker_sav_saves);
    cm_json_int(j, "worker_state_saves", in->worker_state_saves);
    cm_json_str(j, "status", in->status == CM_OK ? "ok" : "failed");
    cm_json_str(j, "message", in->message ? in->message : "");
    put_wall(j, in);
    cp_progress_put_counts(j, p);
    cp_progress_put_balance(j, p);
    if (c->scheme == CP_TIME_STEP || isnan(p->res_final)) cm_json_null(j, "coupling_residual_final");
    else cm_json_num(j, "coupling_residual_final", p->res_final);
    cm_json_num(j, "time_final_s", p->time_s);
    put_results(j, in);
    cm_json_end_object(j);
    int rc = cm_json_write(j, path, NULL);
    cm_json_free(j);
    return rc;
}
