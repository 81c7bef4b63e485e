/*
 * hugepage.h - advice that a large array be backed by transparent huge pages.
 *
 * Measured on this project's 2-core machine: at 40^3 hexahedra the first-touch page faults
 * of mechsim's Gauss-point state, slots and tangent values were about a quarter of a solve's
 * CPU time (mechsim/solve.c), and those of the SA-AMG hierarchy about a fifth of its set-up
 * (common/saamg.c). Contract: cm_hugepage_advise(p, bytes) returns p; for arrays of 8 MiB
 * or more it asks the kernel (madvise MADV_HUGEPAGE) for huge pages over the whole pages
 * inside [p, p + bytes), before the first touch. Advice only: ignored where unsupported,
 * never an error; NULL passes through.
 */
#ifndef CM_HUGEPAGE_H
#define CM_HUGEPAGE_H

#include <stddef.h>

void *cm_hugepage_advise(void *p, size_t bytes);

/* For a program's main() only, before anything else: re-executes the running program
 * (/proc/self/exe, the same argv) with glibc's malloc.hugetlb=1 tunable added to
 * GLIBC_TUNABLES, so that every malloc'd region, the heap's small arrays too, may be backed by
 * transparent huge pages (glibc >= 2.35; an older glibc ignores the tunable). Measured on the
 * 40^3 oedometer (mechsim bench, two pairs side by side at load ~15): minor faults 33 000 ->
 * 8 000, user CPU 3.71, 3.77 -> 3.30, 2.93 s (the vectors of the Gauss-Seidel and Krylov loops,
 * below cm_hugepage_advise's 8 MiB, on huge pages: fewer TLB misses). Returns (doing nothing)
 * when the tunable is already set, when HBSIM_NO_HUGETLB is set, under valgrind (whose tools
 * would not follow the exec) or when the exec fails; otherwise it does not return. Not for
 * programs started once per coupling call (the exec repeats the dynamic loading: a few ms). */
void cm_hugepage_reexec(char **argv);

#endif
