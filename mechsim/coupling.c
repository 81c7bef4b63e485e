/*
 * coupling.c - the coupling functions mechsim owns on its side of the exchange: the porosity
 * update of a successful solve (called by solve.c), and the per-zone quantities exported to
 * the flow side (porosity, its change, permeability factor, Leverett capillary scaling, volumetric strain, mean effective stress, fixed-stress pore
 * compressibility b^2/K_dr and thermal term 3 alpha b; all through mat_poro.h).
 * What it is not: no file I/O (io.c) and no equilibrium solve.
 */
#include "mechsim/coupling.h"
#include "mechsim/ms_internal.h"
#include "mechsim/mat_poro.h"
#include "common/status.h"

#include <math.h>
#include <string.h>

/* Volume-averaged volumetric strain and mean effective stress of zone z (one computation of
 * the zone's Gauss weights for both: model.h). */
static void zone_ev_sm(const ms_model *m, int z, double *ev, double *sm)
{
    double e[6], s[6];
    ms_model_zone_strain_stress(m, z, e, s);
    *ev = e[0] + e[1] + e[2];
    *sm = (s[0] + s[1] + s[2]) / 3.0;
}

int ms_coupling_update_porosity(ms_model *m) { return ms_coupling_update_porosity_range(m, 0, m->nz); }

int ms_coupling_update_porosity_range(ms_model *m, int z0, int z1)
{
    for (int z = z0; z < z1; z++) {
        const ms_material *mt = &m->mat[m->zmat[z]];
        double ev, sm, phi = m->poro[z];
        zone_ev_sm(m, z, &ev, &sm);
        int rc = CM_OK;
        switch (mt->poro_model) {
        case MS_PORO_NONE: break;
        case MS_PORO_POROELASTIC:
            rc = ms_poro_phi_lagrangian(m->poro[z], mt->porosity, mt->biot, mt->grain_bulk_pa,
                                        ev - m->ev_last[z], m->pp[z] - m->pp_last[z], &phi);
            break;
        case MS_PORO_EULERIAN:
            rc = ms_poro_phi_eulerian(m->poro[z], mt->biot, mt->grain_bulk_pa,
                                      ev - m->ev_last[z], m->pp[z] - m->pp_last[z], &phi);
            break;
        case MS_PORO_EMPIRICAL:
            rc = ms_poro_phi_empirical(mt->emp_residual, mt->porosity, mt->emp_a_per_pa, sm, &phi);
            break;
        }
        if (rc != CM_OK) {
            cm_error_prefix("porosity of zone %d (material %s)", z, mt->label);
            return rc;
        }
        m->poro[z] = phi;
        m->ev_last[z] = ev;
        m->pp_last[z] = m->pp[z];
    }
    return CM_OK;
}

int ms_coupling_fields(const ms_model *m, ms_coupling_out *o)
{
    /* The fixed-stress term b^2/K_dr,d uses the drained modulus of the dimension d the mesh
     * resolves, K_dr,d = lambda + 2G/d = K + 2G (1/d - 1/3) (Mikelic & Wheeler 2013; Kim,
     * Tchelepi & Juanes 2011): the constrained modulus K + 4G/3 of a column (one zone across),
     * K + G/3 in plane strain, K in 3-D and in r-z with more than one ring (the hoop strain);
     * docs/mech-coupling.md 3.2. */
    int d = 0;
    for (int i = 0; i < 3; i++) d += (m->dim == 3 || i != 1) && m->n[i] > 1;
    if (m->geom == CM_GEOM_RZ && m->n[0] > 1) d++;
    if (m->general) d = m->dim;   /* a general mesh: n = {zones, 1, 1} says nothing of its shape */
    if (d < 1) d = 1;
    if (d > 3) d = 3;
    for (int z = 0; z < m->nz; z++) {
        const ms_material *mt = &m->mat[m->zmat[z]];
        double ev, sm;
        zone_ev_sm(m, z, &ev, &sm);
        double phi0 = mt->porosity > 0 ? mt->porosity : 1.0;
        double phi = mt->porosity > 0 ? m->poro[z] : 1.0;
        o->porosity[z] = mt->porosity > 0 ? phi : 0.0;
        o->porosity_change[z] = mt->porosity > 0 ? phi - mt->porosity : 0.0;
        o->perm_factor[z] = ms_poro_perm_factor(phi, phi0, mt->perm_c);
        o->pc_scale[z] = ms_poro_pc_factor(phi, phi0, o->perm_factor[z]);
        o->vol_strain[z] = ev;
        o->mean_eff_stress[z] = sm;
        /* b^2/K_dr (K_dr = lambda + 2G/d of the split's dimension d, docs/mech-coupling.md
         * 3.2) and 3 alpha b from the tested function. A material without a porosity model
         * keeps its porosity whatever the strain: its mechanical pore-volume response, the
         * fixed-stress term, is zero (a b^2/K_dr there is a compressibility flow assumes and
         * mechanics never delivers, and the iteration then contracts by only tau/(1 + tau)
         * per iteration: 0.96-0.98 in the low-permeability burden of
         * cases/field-class3-rz-coarse.ini, tau ~ 60) */
        ms_poro_fixed_stress fs;
        int frc = ms_poro_fixed_stress_coeffs(mt->biot, m->K[z], m->G[z], d, mt->grain_bulk_pa,
                                              mt->porosity > 0 ? m->poro[z] : 0.0,
                                              mt->thermal_expansion_per_k, &fs);
        if (frc != CM_OK) {
            cm_error_prefix("export: zone %d (material %s)", z, mt->label);
            return frc;
        }
        int fixed_phi = mt->poro_model == MS_PORO_NONE;
        o->pore_compressibility_mech[z] = fixed_phi ? 0.0 : fs.stab_per_pa;
        o->thermal_pore_coeff[z] = fixed_phi ? 0.0 : fs.dphi_dt_per_k;
        double vals[8] = {o->porosity[z], o->porosity_change[z], o->perm_factor[z], o->pc_scale[z],
                          ev, sm, o->pore_compressibility_mech[z], o->thermal_pore_coeff[z]};
        for (int k = 0; k < 8; k++)
            if (!isfinite(vals[k]))
                CM_FAIL(CM_ERR_NUMERIC, "export: zone %d gives a non-finite coupling value (field %d)", z, k);
    }
    return CM_OK;
}
