/* FMI 2.0 host for valgrind memcheck: per cycle it dlopens the library, instantiates, sets a
 * parameter, initializes, steps, gets, sets, serializes and deserializes states, resets,
 * initializes and steps again, and frees everything; it exits non-zero on any unexpected status.
 * Usage: memcheck LIB URI GUID VR_INPUT VR_RHO VR_PARAM LOAD STEPS CYCLES */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef int fmi2Status;
typedef struct {
    void (*logger)(void *, const char *, fmi2Status, const char *, const char *, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

static void logger(void *env, const char *name, fmi2Status status, const char *category,
                   const char *message, ...) {
    va_list ap;
    (void)env;
    (void)name;
    (void)category;
    va_start(ap, message);
    if (status >= 2) {
        fprintf(stderr, "[status %d] ", status);
        vfprintf(stderr, message, ap);
        fprintf(stderr, "\n");
    }
    va_end(ap);
}

#define LOAD(var, type, name)                                                                   \
    type var = (type)dlsym(lib, name);                                                          \
    if (!var) {                                                                                 \
        fprintf(stderr, "missing symbol %s\n", name);                                           \
        return 2;                                                                               \
    }
#define CHECK(call, want)                                                                       \
    do {                                                                                        \
        int s_ = (call);                                                                        \
        if (s_ != (want)) {                                                                     \
            fprintf(stderr, "%s:%d: %s returned %d, expected %d\n", __FILE__, __LINE__, #call,  \
                    s_, want);                                                                  \
            return 3;                                                                           \
        }                                                                                       \
    } while (0)

typedef fmi2Component (*Instantiate)(const char *, int, const char *, const char *,
                                     const fmi2CallbackFunctions *, int, int);
typedef fmi2Status (*Setup)(fmi2Component, int, double, double, int, double);
typedef fmi2Status (*Simple)(fmi2Component);
typedef fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference *, size_t, const double *);
typedef fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference *, size_t, double *);
typedef fmi2Status (*DoStep)(fmi2Component, double, double, int);
typedef fmi2Status (*GetState)(fmi2Component, fmi2FMUstate *);
typedef fmi2Status (*SetState)(fmi2Component, fmi2FMUstate);
typedef fmi2Status (*FreeState)(fmi2Component, fmi2FMUstate *);
typedef fmi2Status (*StateSize)(fmi2Component, fmi2FMUstate, size_t *);
typedef fmi2Status (*Serialize)(fmi2Component, fmi2FMUstate, char *, size_t);
typedef fmi2Status (*Deserialize)(fmi2Component, const char *, size_t, fmi2FMUstate *);
typedef void (*Free)(fmi2Component);

static int cycle(const char *path, const char *uri, const char *guid, fmi2ValueReference vin,
                 fmi2ValueReference vrho, fmi2ValueReference vpar, double load, int steps,
                 double *rho_out) {
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 2;
    }
    LOAD(instantiate, Instantiate, "fmi2Instantiate");
    LOAD(setup, Setup, "fmi2SetupExperiment");
    LOAD(enter, Simple, "fmi2EnterInitializationMode");
    LOAD(exitinit, Simple, "fmi2ExitInitializationMode");
    LOAD(terminate, Simple, "fmi2Terminate");
    LOAD(reset, Simple, "fmi2Reset");
    LOAD(setreal, SetReal, "fmi2SetReal");
    LOAD(getreal, GetReal, "fmi2GetReal");
    LOAD(dostep, DoStep, "fmi2DoStep");
    LOAD(getstate, GetState, "fmi2GetFMUstate");
    LOAD(setstate, SetState, "fmi2SetFMUstate");
    LOAD(freestate, FreeState, "fmi2FreeFMUstate");
    LOAD(statesize, StateSize, "fmi2SerializedFMUstateSize");
    LOAD(serialize, Serialize, "fmi2SerializeFMUstate");
    LOAD(deserialize, Deserialize, "fmi2DeSerializeFMUstate");
    LOAD(freeinst, Free, "fmi2FreeInstance");

    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c = instantiate("memcheck", 1, guid, uri, &cb, 0, 0);
    if (!c) return 4;
    double par;
    /* A parameter set to its own value (read back after initialization of a throwaway run). */
    CHECK(setup(c, 0, 0.0, 0.0, 0, 0.0), 0);
    CHECK(enter(c), 0);
    CHECK(getreal(c, &vpar, 1, &par), 0);
    CHECK(setreal(c, &vpar, 1, &par), 0);
    CHECK(exitinit(c), 0);
    /* An illegal call: an error with a logged reason, then reset. */
    CHECK(exitinit(c), 3);
    CHECK(reset(c), 0);
    CHECK(setup(c, 0, 0.0, 0.0, 0, 0.0), 0);
    CHECK(enter(c), 0);
    CHECK(exitinit(c), 0);

    double t = 0.0, h = 0.01;
    fmi2FMUstate mid = NULL, copy = NULL;
    double rho_mid = 0.0, rho_again = 0.0;
    for (int k = 1; k <= steps; k++) {
        double f = load * k / steps;
        CHECK(setreal(c, &vin, 1, &f), 0);
        CHECK(dostep(c, t, h, 1), 0);
        t += h;
        if (k == steps / 2) {
            CHECK(getstate(c, &mid), 0);
            CHECK(getreal(c, &vrho, 1, &rho_mid), 0);
            /* Overwrite the same state (the host asks for it again). */
            CHECK(getstate(c, &mid), 0);
        }
    }
    /* Serialize the mid state, deserialize it, restore the copy: rho is the mid value. */
    size_t size = 0;
    CHECK(statesize(c, mid, &size), 0);
    char *bytes = malloc(size);
    CHECK(serialize(c, mid, bytes, size), 0);
    CHECK(deserialize(c, bytes, size, &copy), 0);
    /* A torn copy is refused. */
    fmi2FMUstate bad = NULL;
    CHECK(deserialize(c, bytes, size - 1, &bad), 3);
    free(bytes);
    CHECK(reset(c), 0);
    CHECK(setup(c, 0, 0.0, 0.0, 0, 0.0), 0);
    CHECK(enter(c), 0);
    CHECK(exitinit(c), 0);
    CHECK(setstate(c, copy), 0);
    CHECK(getreal(c, &vrho, 1, &rho_again), 0);
    if (rho_again != rho_mid) {
        fprintf(stderr, "restored rho %.17g differs from %.17g\n", rho_again, rho_mid);
        return 5;
    }
    /* An out-of-range load is discarded; the state stays and stepping goes on after a restore. */
    double huge = 1e12;
    t = h * (steps / 2);
    CHECK(setreal(c, &vin, 1, &huge), 0);
    CHECK(dostep(c, t, h, 1), 2);
    CHECK(setstate(c, mid), 0);
    double f = load;
    CHECK(setreal(c, &vin, 1, &f), 0);
    CHECK(dostep(c, t, h, 1), 0);
    CHECK(getreal(c, &vrho, 1, rho_out), 0);
    CHECK(freestate(c, &mid), 0);
    CHECK(freestate(c, &copy), 0);
    if (mid || copy) return 6;
    CHECK(terminate(c), 0);
    freeinst(c);
    if (dlclose(lib)) return 7;
    return 0;
}

int main(int argc, char **argv) {
    if (argc != 10) {
        fprintf(stderr, "usage: memcheck LIB URI GUID VR_INPUT VR_RHO VR_PARAM LOAD STEPS CYCLES\n");
        return 1;
    }
    fmi2ValueReference vin = (fmi2ValueReference)atoi(argv[4]);
    fmi2ValueReference vrho = (fmi2ValueReference)atoi(argv[5]);
    fmi2ValueReference vpar = (fmi2ValueReference)atoi(argv[6]);
    double load = atof(argv[7]);
    int steps = atoi(argv[8]), cycles = atoi(argv[9]);
    double rho = 0.0, first = 0.0;
    for (int k = 0; k < cycles; k++) {
        int r = cycle(argv[1], argv[2], argv[3], vin, vrho, vpar, load, steps, &rho);
        if (r) {
            fprintf(stderr, "cycle %d failed with %d\n", k, r);
            return r;
        }
        if (k == 0) first = rho;
        if (rho != first) {
            fprintf(stderr, "cycle %d: rho %.17g differs from the first cycle's %.17g\n", k, rho,
                    first);
            return 8;
        }
    }
    printf("rho=%.12f cycles=%d\n", rho, cycles);
    return 0;
}
