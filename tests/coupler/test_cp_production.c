/* test_cp_production.c - the coupler's production accounting (coupler/cp_run.c,
 * accept_production) on a 4 x 6 r-z Class 3 deposit with a bhp well, three 10 s steps:
 *  - the coupler's cumulatives (summary.json results and the last history row) are the sums
 *    over the accepted steps of the accepted flowsim calls' own "production" figures
 *    (flowsim step --summary; flowsim/fs_production.h);
 *  - they equal a flow-only `flowsim run` of the same scene on the same three steps. The
 *    mechanics is made nearly rigid (E = 1e13 Pa, so b^2/K_dr = 1.2e-13 1/Pa) and the flow
 *    side's pore compressibility the same storage (phi0 c_p = 0.3 x 4e-13 = 1.2e-13 1/Pa):
 *    the Jacobian scheme's fixed-stress term is then the flow-only run's, and what the
 *    mechanics' own response can change is bounded by its whole porosity change,
 *    1.2e-13 x 10 MPa = 1.2e-6, against the fluid storage phi c_w dP = 0.3 x 4.5e-10 x
 *    10 MPa = 1.35e-3: <= 1e-3 of the produced mass (measured: 3.4e-4). The methane
 *    released from hydrate (a few 10 g here, 8 MPa at the well, close to P_eq) is the
 *    difference of two 3.4e6 kg inventories: compared within 1e-9 of the inventory, the
 *    level of the Newton balance tolerance (measured: 2e-4 kg = 6e-11). The coupling tolerance
 *    (100 Pa, 1e-7 porosity) moves the well's drawdown (~10 MPa) by 1e-5. Tolerance: 2e-3.
 *  - a run killed after step 1 or 2 and resumed gives cumulatives identical to the
 *    uninterrupted run's (both persistent, the flow worker's warm start on): progress.json's
 *    acc table round-trips exactly. */
#include "tests/testlib.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *prod_scene(const char *dir)
{
    static char path[4096];
    snprintf(path, sizeof path, "%s/prod.ini", dir);
    t_write_text(path,
        "[run]\nname = cp-production\nt_end_s = 30\ndt_init_s = 10\ndt_max_s = 10\n\n"
        "[mesh]\ngeometry = rz\nnx = 4\norigin_x_m = 0.1\nlength_x_m = 49.9\ngrowth_x = 3\ndy_m = 1\n"
        "nz = 6\ndz_m = 30 10 10 100 100 100\n\n"
        "[physics]\nheat = true\nhydrate = equilibrium\ngravity_m_s2 = 9.81\n\n"
        "[material BURDEN]\nporosity = 0.30\npermeability_m2 = 1e-17\npore_compressibility_1_pa = 4e-13\n"
        "grain_density_kg_m3 = 2600\ngrain_heat_capacity_j_kg_k = 1000\nconductivity_dry_w_m_k = 1.0\n"
        "conductivity_wet_w_m_k = 3.1\nrelperm = stone\nrelperm_n = 3.572\ns_lr = 0.25\ns_gr = 0.02\n"
        "saturation_basis = pore\nperm_reduction = none\ncapillary = vangenuchten\nvg_alpha_1_pa = 1e-5\n"
        "vg_m = 0.45\nvg_s_lr = 0.24\npc_max_pa = 1e6\n\n"
        "[material HL]\nregion_m = 0 1000 -1 1 30 50\nporosity = 0.30\npermeability_m2 = 1e-12\n"
        "pore_compressibility_1_pa = 4e-13\ngrain_density_kg_m3 = 2600\ngrain_heat_capacity_j_kg_k = 1000\n"
        "conductivity_dry_w_m_k = 1.0\nconductivity_wet_w_m_k = 3.1\nrelperm = stone\nrelperm_n = 3.572\n"
        "s_lr = 0.25\ns_gr = 0.02\nsaturation_basis = pore\nperm_reduction = none\ncapillary = vangenuchten\n"
        "vg_alpha_1_pa = 1e-5\nvg_m = 0.45\nvg_s_lr = 0.24\npc_max_pa = 1e6\n\n"
        "[initial]\nwater_depth_m = 1000\nseafloor_temperature_degC = 4\ngeothermal_k_per_m = 0.03\n"
        "seafloor_z_m = 350\n\n[initial SEDIMENT]\nstate = Aqu\n\n"
        "[initial HL]\ndepth_below_seafloor_m = 300 320\nstate = AqH\nsat_hydrate = 0.6\n\n"
        "[boundary TOP]\nface = zmax\nstate = initial\n\n[boundary BOTTOM]\nface = zmin\nstate = initial\n\n"
        "[well W]\ntype = vertical\nz_top_m = 50\nz_bottom_m = 30\ncontrol = bhp\nbhp_pa = 8e6\n"
        "reference_z_m = 50\n\n"
        "[monitor WELL]\ncell_xyz_m = 0.15 0 40\n\n"
        "[mechanics]\ngravity_m_s2 = 9.81\nbiot_coefficient = 1\nreference_temperature_k = 277.15\n"
        "reset_displacement = true\ncompaction_layer = HL\nwell_z_m = 30 50\n\n"
        "[mech_material ALL]\nmodel = elastic\nyoungs_modulus_pa = 1e13\npoisson_ratio = 0.30\n"
        "grain_density_kg_m3 = 2650\nporosity = 0.30\nthermal_expansion_per_k = 0\n\n"
        "[mech_material HL]\nmodel = elastic\nyoungs_modulus_pa = 1e13\npoisson_ratio = 0.30\n"
        "grain_density_kg_m3 = 2650\nporosity = 0.30\nthermal_expansion_per_k = 0\nregion_m = -1e6 1e6 -1e6 1e6 30 50\n\n"
        "[mech_initial]\nstress = geostatic\nwater_depth_m = 1000\nsea_water_density_kg_m3 = 1025\n"
        "pore_pressure = hydrostatic\nfluid_density_kg_m3 = 1005\ntemperature_k = 277.15\n"
        "temperature_gradient_k_m = 0.03\nk0 = 0.5\n\n"
        "[mech_boundary WELLBORE]\nface = xmin\ntype = roller\n\n[mech_boundary FAR]\nface = xmax\ntype = roller\n\n"
        "[mech_boundary BASE]\nface = zmin\ntype = fixed\n\n"
        "[mech_boundary SEAFLOOR]\nface = zmax\ntype = traction\npressure_pa = sea\n\n"
        "[coupling]\nscheme = jacobian\ndt_init_s = 10\ndt_max_s = 10\ntol_porosity = 1e-7\ntol_pressure_pa = 100\n"
        /* every step a checkpoint: progress.json then holds each step (with persistent workers
         * only a checkpoint commits: coupler/cp_protocol.h), where the resume below is killed */
        "checkpoint_interval_s = 0\n");
    return path;
}

/* Sum over the steps of history.csv of the accepted flow call's production figure `key`
 * (the highest attempt's summary of iteration coupling_iterations - 1). */
static double sum_children(const char *run, const char *key, int *steps)
{
    char hp[8192], line[65536];
    snprintf(hp, sizeof hp, "%s/history.csv", run);
    FILE *f = fopen(hp, "r");
    CHECK(f != NULL);
    double s = 0;
    *steps = 0;
    CHECK(fgets(line, sizeof line, f) != NULL); /* header */
    while (fgets(line, sizeof line, f)) {
        long n = 0;
        int iters = 0;
        double t, td, dt, r1, r2;
        CHECK(sscanf(line, "%ld,%lf,%lf,%lf,%d,%lf,%lf", &n, &t, &td, &dt, &iters, &r1, &r2) >= 5);
        char js[8192] = "";
        for (int a = 9; a >= 0 && !js[0]; a--) {
            char p[8192];
            snprintf(p, sizeof p, "%s/logs/step_%06ld/a%d_i%02d_flow.json", run, n, a, iters - 1);
            FILE *g = fopen(p, "r");
            if (g) { fclose(g); snprintf(js, sizeof js, "%s", p); }
        }
        CHECK_MSG(js[0], "no flow summary for step %ld", n);
        s += t_json_num(js, key);
        (*steps)++;
    }
    fclose(f);
    return s;
}

TEST(cp_production_sums_flow_only_and_resume)
{
    const char *d = t_tmpdir();
    const char *sc = prod_scene(d);
    char out[16384], run[4096], flow[4096], res[4096], sj[8192], fj[8192], rj[8192];
    snprintf(run, sizeof run, "%s/run", d);
    snprintf(flow, sizeof flow, "%s/flow", d);
    snprintf(res, sizeof res, "%s/resumed", d);
    /* persistent workers (flowsim serve's warm start on), as the run resumed below */
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler run %s --out %s --workers persistent --quiet", t_bin(), sc,
                    run) == 0, "%s", out);
    snprintf(sj, sizeof sj, "%s/summary.json", run);
    static const char *const keys[3][2] = {{"results.methane_produced_cum_kg", "production.methane_produced_cum_kg"},
                                           {"results.water_produced_cum_kg", "production.water_produced_cum_kg"},
                                           {"results.methane_released_cum_kg", "production.methane_released_cum_kg"}};
    CHECK_MSG(t_run(out, sizeof out, "%s/flowsim run %s --out %s --quiet", t_bin(), sc, flow) == 0, "%s", out);
    snprintf(fj, sizeof fj, "%s/summary.json", flow);
    for (int i = 0; i < 3; i++) {
        int steps = 0;
        double cp = t_json_num(sj, keys[i][0]), kids = sum_children(run, keys[i][1], &steps);
        double fo = t_json_num(fj, keys[i][1]);
        printf("  %s: coupler %.10g, sum of %d calls %.10g, flow-only %.10g (rel %.2e)\n", keys[i][0], cp, steps, kids,
               fo, (cp - fo) / fo);
        CHECK_INT(steps, 3);
        CHECK_REL(cp, kids, 1e-12); /* the same doubles added in the same order */
        if (i < 2) {
            CHECK(cp > 0);
            CHECK_REL(cp, fo, 2e-3);
        } else { /* the release is a difference of two 3.4e6 kg inventories: their Newton-level noise */
            double m0 = t_json_num(sj, "results.methane_inventory_kg.total_initial");
            CHECK_MSG(fabs(cp - fo) <= 1e-9 * m0, "released %.6g vs %.6g kg", cp, fo);
        }
    }
    /* GWR as flowsim defines it: std m3 of CH4 over m3 of water (fs_production.h) */
    double gwr = t_json_num(sj, "results.methane_produced_cum_kg") / 0.7157367 /
                 (t_json_num(sj, "results.water_produced_cum_kg") / 1000.0);
    CHECK_REL(t_json_num(sj, "results.gas_water_ratio_final"), gwr, 1e-12);
    CHECK_REL(t_json_num(sj, "results.gas_water_ratio_final"), t_json_num(fj, "production.gas_water_ratio_final"), 4e-3);
    CHECK(fabs(t_json_num(fj, "production.methane_inventory_kg.closure_rel")) < 1e-6);
    CHECK(fabs(t_json_num(sj, "results.methane_inventory_kg.closure_rel")) < 1e-6);
    /* a resume continues the account exactly: killed where progress.json holds step 1 or 2
     * (the call that lands there depends on iteration counts: a few kill points tried) */
    int landed = 0;
    for (int call = 8; call <= 80 && !landed; call += 8) {
        snprintf(res, sizeof res, "%s/resumed%d", d, call);
        int rc = t_run(out, sizeof out, "HBSIM_CP_SELFKILL=%d %s/coupler run %s --out %s --workers persistent --quiet", call,
                       t_bin(), sc, res);
        if (rc == 0) break; /* the run ended before that call */
        CHECK_MSG(rc == 128 + 9, "self-kill: exit %d: %s", rc, out);
        char pj[8192];
        snprintf(pj, sizeof pj, "%s/progress.json", res);
        double st = t_json_num(pj, "step");
        if (st >= 1 && st <= 2) landed = 1;
    }
    CHECK_MSG(landed, "no kill point landed after step 1 or 2");
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler resume %s --quiet", t_bin(), res) == 0, "%s", out);
    snprintf(rj, sizeof rj, "%s/summary.json", res);
    for (int i = 0; i < 3; i++) CHECK(t_json_num(rj, keys[i][0]) == t_json_num(sj, keys[i][0]));
    CHECK(t_json_num(rj, "results.gas_water_ratio_final") == t_json_num(sj, "results.gas_water_ratio_final"));
}
