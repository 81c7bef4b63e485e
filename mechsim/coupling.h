/*
 * coupling.h - mechsim's side of the flow coupling functions (see coupling.c).
 * Porosity is advanced once per successful solve (ms_coupling_update_porosity, called by
 * the solver) from the zone's volumetric-strain and pore-pressure change since the previous
 * solve (poroelastic) or from the mean effective stress (empirical); the exported fields are
 * computed from the current state. Arrays are nz long, caller-owned.
 */
#ifndef MS_COUPLING_H
#define MS_COUPLING_H

#include "mechsim/model.h"

typedef struct {
    double *porosity, *porosity_change, *perm_factor, *pc_scale;
    double *vol_strain, *mean_eff_stress, *pore_compressibility_mech, *thermal_pore_coeff;
} ms_coupling_out;

int ms_coupling_update_porosity(ms_model *m);
/* The same for the zones z0 .. z1 - 1 only (each MPI rank its own zones, mechsim/mpi_solve.h:
 * the update of a zone reads that zone's state alone). */
int ms_coupling_update_porosity_range(ms_model *m, int z0, int z1);
/* CM_ERR_NUMERIC if any value is not finite. */
int ms_coupling_fields(const ms_model *m, ms_coupling_out *o);

#endif
