/* test_ex_schema.c - issue 10 (d): `exchange check` and the readers enforce, per file kind,
 * the required fields and every field's physical range (exchange/schema.c), refuse unknown
 * kinds, and pass what flowsim writes. */
#include "tests/testlib.h"
#include "exchange/check.h"
#include "exchange/reader.h"
#include "exchange/schema.h"
#include "exchange/writer.h"
#include "common/status.h"

#include <hdf5.h>
#include <stdio.h>
#include <string.h>

#define NC 5

static char out[16384];

/* A healthy mech_to_flow file (what mechsim/io.c writes), without `skip` if given. */
static void write_m2f(const char *path, const char *skip)
{
    static const char *const names[] = {"porosity", "porosity_change", "perm_factor", "pc_scale",
                                        "vol_strain", "mean_eff_stress",
                                        "pore_compressibility_mech", "thermal_pore_coeff",
                                        "pore_pressure_effective", "temperature"};
    static const double vals[] = {0.3, -1e-3, 0.98, 1.01, -2e-3, -4e6, 2e-9, 1e-5, 5e6, 285.0};
    ex_header h;
    ex_header_init(&h, EX_KIND_MECH_TO_FLOW);
    h.n_cells = NC;
    ex_writer *w;
    CHECK_MSG(ex_writer_open(path, &h, NULL, &w) == CM_OK, "%s", cm_error_msg());
    for (int f = 0; f < 10; f++) {
        if (skip && !strcmp(skip, names[f])) continue;
        double v[NC];
        for (int c = 0; c < NC; c++) v[c] = vals[f] * (1.0 + 0.01 * c);
        CHECK_INT(ex_writer_put(w, names[f], v, NC), CM_OK);
    }
    CHECK_MSG(ex_writer_commit(w) == CM_OK, "%s", cm_error_msg());
}

/* Exchange the contents of two same-shaped datasets (as the attacker did). */
static void swap_dsets(const char *path, const char *a, const char *b)
{
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
    CHECK(f >= 0);
    double va[NC], vb[NC];
    hid_t da = H5Dopen2(f, a, H5P_DEFAULT), db = H5Dopen2(f, b, H5P_DEFAULT);
    CHECK(da >= 0 && db >= 0);
    CHECK(H5Dread(da, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, va) >= 0);
    CHECK(H5Dread(db, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, vb) >= 0);
    CHECK(H5Dwrite(da, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, vb) >= 0);
    CHECK(H5Dwrite(db, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, va) >= 0);
    H5Dclose(da);
    H5Dclose(db);
    CHECK(H5Fclose(f) >= 0);
}

static void set_kind(const char *path, const char *kind)
{
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
    CHECK(f >= 0);
    H5Adelete(f, "kind");
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, strlen(kind) + 1);
    hid_t s = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(f, "kind", t, s, H5P_DEFAULT, H5P_DEFAULT);
    CHECK(a >= 0 && H5Awrite(a, t, kind) >= 0);
    H5Aclose(a);
    H5Sclose(s);
    H5Tclose(t);
    CHECK(H5Fclose(f) >= 0);
}

TEST(ex_schema_missing_field_unknown_kind_and_swaps_rejected)
{
    char path[512];
    snprintf(path, sizeof path, "%s/m2f.h5", t_tmpdir());
    write_m2f(path, NULL);
    CHECK_INT(t_run(out, sizeof out, "%s/exchange check %s", t_bin(), path), 0);
    CHECK_HAS(out, "mech_to_flow");
    /* No porosity: check and the reader flowsim uses both refuse it. */
    write_m2f(path, "porosity");
    CHECK_INT(t_run(out, sizeof out, "%s/exchange check %s", t_bin(), path), 1);
    CHECK_HAS(out, "m2f.h5");
    CHECK_HAS(out, "must have field 'porosity'");
    ex_reader *r;
    CHECK_INT(ex_reader_open(path, &r), CM_ERR_FORMAT);
    CHECK_HAS(cm_error_msg(), "'porosity'");
    /* A garbage kind. */
    write_m2f(path, NULL);
    set_kind(path, "zzz_garbage");
    CHECK_INT(t_run(out, sizeof out, "%s/exchange check %s", t_bin(), path), 1);
    CHECK_HAS(out, "m2f.h5");
    CHECK_HAS(out, "unknown kind 'zzz_garbage'");
    CHECK_INT(ex_reader_open(path, &r), CM_ERR_FORMAT);
    /* Swapped fields: temperature <-> porosity (porosity 285, temperature 0.3 K). */
    write_m2f(path, NULL);
    swap_dsets(path, "/cell/temperature", "/cell/porosity");
    CHECK_INT(t_run(out, sizeof out, "%s/exchange check %s", t_bin(), path), 1);
    CHECK_HAS(out, "m2f.h5");
    CHECK_HAS(out, "field 'porosity' = 285");
    CHECK_HAS(out, "outside (0, 1)");
    CHECK_INT(ex_reader_open(path, &r), CM_OK);
    double v[NC];
    CHECK_INT(ex_reader_get(r, "temperature", v, NC), CM_ERR_FORMAT);   /* 0.3 K */
    CHECK_HAS(cm_error_msg(), "'temperature'");
    CHECK_HAS(cm_error_msg(), "[150, 700]");
    ex_reader_close(r);
}

/* Every pair of a healthy mech_to_flow file's fields of different units, swapped: all rejected
 * by check (the 18 of 18 swaps were accepted). Not counted, because no per-field bound
 * can tell them apart: fields of equal units (porosity, perm_factor, pc_scale are all "1";
 * mean_eff_stress and pore_pressure_effective both Pa), and thermal_pore_coeff (~1e-5 1/K),
 * whose plausible values overlap those of pore_compressibility_mech (~1e-9..1e-5 1/Pa). */
TEST(ex_schema_every_swap_of_fields_of_different_units_rejected)
{
    static const char *const names[] = {"porosity", "mean_eff_stress", "pore_compressibility_mech",
                                        "pore_pressure_effective", "temperature"};
    char path[512];
    snprintf(path, sizeof path, "%s/m2f.h5", t_tmpdir());
    int n = 0, rejected = 0;
    for (int i = 0; i < 5; i++)
        for (int j = i + 1; j < 5; j++) {
            if (!strcmp(ex_field_find(names[i])->units, ex_field_find(names[j])->units)) continue;
            write_m2f(path, NULL);
            char a[64], b[64];
            snprintf(a, sizeof a, "/cell/%s", names[i]);
            snprintf(b, sizeof b, "/cell/%s", names[j]);
            swap_dsets(path, a, b);
            n++;
            if (ex_check_file(path, NULL, 0) == CM_ERR_FORMAT) rejected++;
            else t_info("accepted: %s <-> %s", names[i], names[j]);
        }
    t_info("%d of %d swaps rejected", rejected, n);
    CHECK_INT(n, 9);
    CHECK_INT(rejected, n);
}

TEST(ex_schema_flowsim_run_directory_passes_check)
{
    char run[512];
    snprintf(run, sizeof run, "%s/run", t_tmpdir());
    CHECK_INT(t_run(out, sizeof out, "%s/flowsim run cases/verify-theis.ini --out %s", t_bin(), run), 0);
    int rc = t_run(out, sizeof out, "%s/exchange check %s", t_bin(), run);
    CHECK_MSG(rc == 0, "exit %d: %s", rc, out);
    CHECK_HAS(out, "restart.h5  (flow_state");
    CHECK_HAS(out, "results.h5  (results");
    char rs[600];
    snprintf(rs, sizeof rs, "%s/restart.h5", run);
    CHECK_INT(t_run(out, sizeof out, "%s/exchange ls %s", t_bin(), rs), 0);
    CHECK_HAS(out, "kind         flow_state");
    CHECK_HAS(out, "scene        verify-theis");
    /* The state file's datasets are checked too: a phase state out of 0..11 is refused, and
     * 11 (GSH, flowsim/fs_state.h's appended state, which a field run's final state holds)
     * is accepted. */
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    for (int bad = 11; bad <= 12; bad++) {
        hid_t f = H5Fopen(rs, H5F_ACC_RDWR, H5P_DEFAULT);
        hid_t d = H5Dopen2(f, "/state", H5P_DEFAULT);
        hid_t s = H5Dget_space(d);
        hsize_t one = 1, at = 0;
        H5Sselect_elements(s, H5S_SELECT_SET, 1, &at);
        hid_t ms = H5Screate_simple(1, &one, NULL);
        CHECK(H5Dwrite(d, H5T_NATIVE_INT, ms, s, H5P_DEFAULT, &bad) >= 0);
        H5Sclose(ms);
        H5Sclose(s);
        H5Dclose(d);
        CHECK(H5Fclose(f) >= 0);
        int ec = t_run(out, sizeof out, "%s/exchange check %s", t_bin(), rs);
        if (bad == 11) { CHECK_MSG(ec == 0, "state 11 (GSH) refused:\n%s", out); continue; }
        CHECK_INT(ec, 1);
        CHECK_HAS(out, "restart.h5");
        CHECK_HAS(out, "/state = 12");
    }
}

TEST(ex_schema_kinds_and_required_lists_consistent_with_registry)
{
    static const char *const kinds[] = {"flow_to_mech", "mech_to_flow", "mesh", "results",
                                        "flow_state"};
    for (int k = 0; k < 5; k++) {
        CHECK(ex_schema_kind_known(kinds[k]));
        for (const char *const *r = ex_schema_required(kinds[k]); *r; r++)
            CHECK_MSG(ex_field_find(*r) != NULL, "%s requires unregistered '%s'", kinds[k], *r);
    }
    CHECK(!ex_schema_kind_known("flow_restart"));
    CHECK(!ex_schema_kind_known(""));
    /* A writer cannot make a file of an unknown kind either. */
    ex_header h;
    ex_header_init(&h, "flow_restart");
    h.n_cells = 1;
    ex_writer *w;
    char path[512];
    snprintf(path, sizeof path, "%s/k.h5", t_tmpdir());
    CHECK_INT(ex_writer_open(path, &h, NULL, &w), CM_ERR_INPUT);
    CHECK_HAS(cm_error_msg(), "unknown kind 'flow_restart'");
    /* Ranges: a value at the inside of each bound passes, the far side fails. */
    const ex_field_desc *sa = ex_field_find("sat_aqueous"), *t = ex_field_find("temperature");
    double ok[2] = {0.0, 1.0}, hi[1] = {1.001}, tk[2] = {150.0, 700.0}, tc[1] = {25.0};
    CHECK_INT(ex_schema_check_values("x.h5", "", sa, ok, 2), CM_OK);
    CHECK_INT(ex_schema_check_values("x.h5", "", sa, hi, 1), CM_ERR_FORMAT);
    CHECK_HAS(cm_error_msg(), "x.h5");
    CHECK_INT(ex_schema_check_values("x.h5", "", t, tk, 2), CM_OK);
    CHECK_INT(ex_schema_check_values("x.h5", "", t, tc, 1), CM_ERR_FORMAT);   /* deg C, not K */
}
