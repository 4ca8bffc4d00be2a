/* A long FMI 2.0 co-simulation run linked with the model sources, for valgrind
 * (memcheck) and for resident memory over a long run.
 *
 * Every `every` steps it takes, serializes, deserializes, sets and frees an
 * FMU state (the allocating calls), and prints the resident set size read from
 * /proc/self/statm.  Parameters are given as VR=VALUE pairs.
 *
 * Usage: long_cs T_END STEP EVERY [VR=VALUE ...]
 * Prints "rss t pages", then "final t X V_s x1 v1 ..." (V_s = X(T)/T, X(0) = 0) and
 * "switches n1 n2 ..." (mode switches of each module). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "interface.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env; (void)name; (void)category;
    if (status != fmi2OK) fprintf(stderr, "FMU: %s\n", message);
}

static long rss_pages(void) {
    long size = 0, resident = 0;
    FILE *f = fopen("/proc/self/statm", "r");
    if (!f) return -1;
    if (fscanf(f, "%ld %ld", &size, &resident) != 2) resident = -1;
    fclose(f);
    return resident;
}

int main(int argc, char **argv) {
    if (argc < 4) {
        fprintf(stderr, "usage: %s T_END STEP EVERY [VR=VALUE ...]\n", argv[0]);
        return 2;
    }
    double t_end = atof(argv[1]), h = atof(argv[2]);
    long every = atol(argv[3]);
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c = fmi2Instantiate("long", fmi2CoSimulation, MODEL_GUID, NULL, &cb, 0, 0);
    if (!c) return 1;
    for (int k = 4; k < argc; k++) {
        fmi2ValueReference vr = (fmi2ValueReference)strtoul(argv[k], NULL, 10);
        const char *eq = strchr(argv[k], '=');
        fmi2Real v = eq ? atof(eq + 1) : 0.0;
        if (fmi2SetReal(c, &vr, 1, &v) != fmi2OK) return 1;
    }
    if (fmi2SetupExperiment(c, 0, 0, 0.0, 0, 0) != fmi2OK || fmi2EnterInitializationMode(c) != fmi2OK ||
        fmi2ExitInitializationMode(c) != fmi2OK)
        return 1;
    long n = (long)ceil(t_end / h - 1e-9);
    double t = 0.0;
    for (long k = 0; k < n; k++) {
        double step = (k == n - 1) ? t_end - t : h;
        if (fmi2DoStep(c, t, step, fmi2True) != fmi2OK) return 1;
        t = (k == n - 1) ? t_end : t + step;
        if (every > 0 && (k % every == 0 || k == n - 1)) {
            fmi2FMUstate s = NULL, s2 = NULL;
            size_t size = 0;
            if (fmi2GetFMUstate(c, &s) != fmi2OK || fmi2SerializedFMUstateSize(c, s, &size) != fmi2OK) return 1;
            fmi2Byte *bytes = malloc(size);
            if (!bytes || fmi2SerializeFMUstate(c, s, bytes, size) != fmi2OK ||
                fmi2DeSerializeFMUstate(c, bytes, size, &s2) != fmi2OK || fmi2SetFMUstate(c, s2) != fmi2OK)
                return 1;
            free(bytes);
            fmi2FreeFMUstate(c, &s);
            fmi2FreeFMUstate(c, &s2);
            printf("rss %.17g %ld\n", t, rss_pages());
        }
    }
    fmi2ValueReference vrs[1 + 2 * N_MODULES];
    fmi2Real out[1 + 2 * N_MODULES];
    vrs[0] = VR_X;
    for (int i = 0; i < N_MODULES; i++) {
        vrs[1 + 2 * i] = VR_MODULE_STRIDE * (i + 1) + MF_x;
        vrs[2 + 2 * i] = VR_MODULE_STRIDE * (i + 1) + MF_v;
    }
    if (fmi2GetReal(c, vrs, 1 + 2 * N_MODULES, out) != fmi2OK) return 1;
    printf("final %.17g %.17g %.17g", t, out[0], out[0] / t);
    for (int i = 0; i < 2 * N_MODULES; i++) printf(" %.17g", out[1 + i]);
    printf("\n");
    fmi2Integer sw[N_MODULES];
    for (int i = 0; i < N_MODULES; i++) vrs[i] = VR_MODULE_STRIDE * (i + 1) + MF_switches;
    if (fmi2GetInteger(c, vrs, N_MODULES, sw) != fmi2OK) return 1;
    printf("switches");
    for (int i = 0; i < N_MODULES; i++) printf(" %d", (int)sw[i]);
    printf("\n");
    fmi2Terminate(c);
    fmi2FreeInstance(c);
    return 0;
}
