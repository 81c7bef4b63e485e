/* hugepage.c - see hugepage.h. */
#include "hugepage.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

void *cm_hugepage_advise(void *p, size_t bytes)
{
#ifdef MADV_HUGEPAGE
    if (p && bytes >= ((size_t)8 << 20)) {
        uintptr_t a = ((uintptr_t)p + 4095) & ~(uintptr_t)4095, e = ((uintptr_t)p + bytes) & ~(uintptr_t)4095;
        if (e > a) (void)madvise((void *)a, e - a, MADV_HUGEPAGE);
    }
#endif
    return p;
}

void cm_hugepage_reexec(char **argv)
{
#ifdef __linux__
    const char *t = getenv("GLIBC_TUNABLES"), *pre = getenv("LD_PRELOAD");
    if (getenv("HBSIM_NO_HUGETLB") || (t && strstr(t, "glibc.malloc.hugetlb")) ||
        (pre && (strstr(pre, "vgpreload") || strstr(pre, "valgrind"))))
        return;
    char old[2048] = "", val[2100];
    int had = t != NULL;
    if (had) snprintf(old, sizeof old, "%s", t);
    int n = had && old[0] ? snprintf(val, sizeof val, "%s:glibc.malloc.hugetlb=1", old)
                          : snprintf(val, sizeof val, "glibc.malloc.hugetlb=1");
    if (n <= 0 || (size_t)n >= sizeof val || setenv("GLIBC_TUNABLES", val, 1) != 0) return;
    /* the program's own path, not /proc/self/exe: the kernel names a process after the file
     * it executes, so an exec of /proc/self/exe would show as "exe" in ps, top and perf */
    char self[4096];
    ssize_t len = readlink("/proc/self/exe", self, sizeof self - 1);
    if (len > 0 && (size_t)len < sizeof self - 1) {
        self[len] = '\0';
        execv(self, argv);
    }
    /* the exec failed: this process goes on as it was */
    if (had) setenv("GLIBC_TUNABLES", old, 1);
    else unsetenv("GLIBC_TUNABLES");
#else
    (void)argv;
#endif
}
