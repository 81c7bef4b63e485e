/*
 * cp_production.h - what an accepted step adds to the run's results: its history.csv row
 * (the monitor cells' pressures, temperature, saturations, porosity and mechsim's histories
 * of them; settlement, ice cells, plastic zones) and the accumulated results in the commit
 * record (well minima, ice and plastic first times, mobilised strength, deposit figures),
 * and, for a scene with wells, the production account.
 *
 * Production: every accepted step's flowsim call reports its own account from the state it
 * starts from (flowsim step's summary "production", flowsim/fs_production.h); the calls
 * start from the state the previous accepted call ended with, so their sums are the run's
 * cumulatives: methane and water produced, methane released (kg), the step-average rates
 * Q_P, Q_W, Q_R (kg/s), the gas-water ratio R_GW (standard m3 of methane per m3 of water)
 * and the methane closure (initial - final - produced + inflow) / initial, from the first
 * call's start and the last call's end inventories.
 *
 * Contract: cp_production_accept() appends the step's row (without its newline) to the
 * run folder's history and updates p; CM_ERR_FORMAT naming the flowsim summary when the
 * scene has wells and the summary has no finite production block (an older flowsim), the
 * record then partly updated (the caller returns to the commit). A mechsim summary that
 * cannot be read leaves its columns NaN.
 */
#ifndef CP_PRODUCTION_H
#define CP_PRODUCTION_H

#include "coupler/cp_config.h"
#include "coupler/cp_rundir.h"
#include "exchange/summary.h"

/* Standard conditions as flowsim/fs_production.h defines them (101325 Pa, 273.15 K, ideal
 * gas; produced water at 1000 kg/m3) */
#define CP_RHO_CH4_STD_KG_M3 0.7157367
#define CP_RHO_WATER_STD_KG_M3 1000.0

/* The accepted iteration's cell fields (n cells): from its flow_to_mech (pressures,
 * temperature, saturations) and mech_to_flow (porosity). */
typedef struct {
    int n;
    const double *p_eff, *p_aq, *p_gas, *t, *s_aq, *s_gas, *s_h, *s_ice, *phi;
} cp_step_fields;

/* The accepted step n (t its end, dt its length; k its accepted iteration with residuals
 * r_phi, r_p): ms_json and fs_json the accepted iteration's mechsim and flowsim summaries. */
/* ms, fs: the accepted calls' summaries as their launch parsed and checked them
 * (cp_protocol_summary()), so they are not read and parsed again; either NULL: read from its
 * file (ms_json, fs_json, which also name it in messages). */
int cp_production_accept(cp_rundir *d, cp_progress *p, const cp_config *c, const cp_step_fields *f,
                         const ex_summary *ms, const ex_summary *fs, const char *ms_json, const char *fs_json, long n,
                         double t, double dt, int k, double r_phi, double r_p);

/* R_GW [standard m3 CH4 / m3 water], 0 before any water. */
double cp_production_gwr(const cp_progress *p);
/* (initial - final - produced + inflow) / initial over the run. */
double cp_production_closure(const cp_progress *p);

#endif
