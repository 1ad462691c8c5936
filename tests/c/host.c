/* Minimal FMI 2.0 co-simulation host: dlopens the FMU library (several times, to check that it
 * survives being loaded and unloaded), runs instantiate -> setup -> init -> step -> free, and
 * prints the final outputs. Usage: host LIB RESOURCE_URI GUID VR_INPUT VR_RHO VR_THETA1 LOAD STEPS */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef unsigned int fmi2ValueReference;
typedef int fmi2Status;
typedef struct {
    void (*logger)(void *, const char *, fmi2Status, const char *, const char *, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

static int n_logged = 0;
static void logger(void *env, const char *name, fmi2Status status, const char *category,
                   const char *message, ...) {
    va_list ap;
    (void)env;
    n_logged++;
    fprintf(stderr, "[%s] %s (status %d): ", name, category, status);
    va_start(ap, message);
    vfprintf(stderr, message, ap);
    va_end(ap);
    fprintf(stderr, "\n");
}

#define LOAD(var, type, name)                                            \
    type var = (type)dlsym(lib, name);                                   \
    if (!var) {                                                          \
        fprintf(stderr, "missing symbol %s\n", name);                    \
        return 2;                                                        \
    }

typedef fmi2Component (*Instantiate)(const char *, int, const char *, const char *,
                                     const fmi2CallbackFunctions *, int, int);
typedef fmi2Status (*Setup)(fmi2Component, int, double, double, int, double);
typedef fmi2Status (*Simple)(fmi2Component);
typedef fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference *, size_t, const double *);
typedef fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference *, size_t, double *);
typedef fmi2Status (*DoStep)(fmi2Component, double, double, int);
typedef void (*Free)(fmi2Component);
typedef const char *(*Str)(void);

static int run_once(const char *path, const char *uri, const char *guid, fmi2ValueReference vin,
                    fmi2ValueReference vrho, fmi2ValueReference vth, double load, int steps,
                    int print) {
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 2;
    }
    LOAD(version, Str, "fmi2GetVersion");
    LOAD(platform, Str, "fmi2GetTypesPlatform");
    LOAD(instantiate, Instantiate, "fmi2Instantiate");
    LOAD(setup, Setup, "fmi2SetupExperiment");
    LOAD(enter, Simple, "fmi2EnterInitializationMode");
    LOAD(exitinit, Simple, "fmi2ExitInitializationMode");
    LOAD(terminate, Simple, "fmi2Terminate");
    LOAD(setreal, SetReal, "fmi2SetReal");
    LOAD(getreal, GetReal, "fmi2GetReal");
    LOAD(dostep, DoStep, "fmi2DoStep");
    LOAD(freeinst, Free, "fmi2FreeInstance");
    if (strcmp(version(), "2.0") != 0 || strcmp(platform(), "default") != 0) {
        fprintf(stderr, "bad version/platform\n");
        return 3;
    }
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    /* A wrong GUID must be refused with a logged reason. */
    int before = n_logged;
    if (instantiate("bad", 1, "{not-the-guid}", uri, &cb, 0, 0) != NULL || n_logged == before) {
        fprintf(stderr, "bad GUID accepted or not logged\n");
        return 4;
    }
    fmi2Component c = instantiate("host", 1, guid, uri, &cb, 0, 0);
    if (!c) return 5;
    /* Stepping before initialization is an illegal call. */
    if (dostep(c, 0.0, 0.1, 1) != 3) {
        fprintf(stderr, "doStep before init not refused\n");
        return 6;
    }
    freeinst(c);
    c = instantiate("host", 1, guid, uri, &cb, 0, 0);
    if (!c) return 5;
    if (setup(c, 0, 0.0, 0.0, 0, 0.0) || enter(c) || exitinit(c)) return 7;
    double t = 0.0, h = 10.0 / steps;
    for (int k = 1; k <= steps; k++) {
        double f = load * k / steps;
        if (setreal(c, &vin, 1, &f)) return 8;
        if (dostep(c, t, h, 1)) return 9;
        t += h;
    }
    double rho, th;
    if (getreal(c, &vrho, 1, &rho) || getreal(c, &vth, 1, &th)) return 10;
    if (print) printf("rho=%.9f theta1=%.9f\n", rho, th);
    if (terminate(c)) return 11;
    freeinst(c);
    if (dlclose(lib)) return 12;
    return 0;
}

int main(int argc, char **argv) {
    if (argc != 9) {
        fprintf(stderr, "usage: host LIB URI GUID VR_INPUT VR_RHO VR_THETA1 LOAD STEPS\n");
        return 1;
    }
    fmi2ValueReference vin = (fmi2ValueReference)atoi(argv[4]);
    fmi2ValueReference vrho = (fmi2ValueReference)atoi(argv[5]);
    fmi2ValueReference vth = (fmi2ValueReference)atoi(argv[6]);
    double load = atof(argv[7]);
    int steps = atoi(argv[8]);
    for (int cycle = 0; cycle < 10; cycle++) {
        int r = run_once(argv[1], argv[2], argv[3], vin, vrho, vth, load, steps, cycle == 9);
        if (r) {
            fprintf(stderr, "cycle %d failed with %d\n", cycle, r);
            return r;
        }
    }
    return 0;
}
