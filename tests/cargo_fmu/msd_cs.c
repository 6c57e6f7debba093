/* Co-Simulation of one FMI 2.0 binary from C, as a master on any platform
 * would run it: `msd_cs LIBRARY GUID VR STOP STEP` instantiates it, keeps
 * the defaults, steps from 0 to STOP by STEP and prints, after
 * initialization and after each step, "t value" of the Real variable VR in
 * C99 hex floats (%a, every bit). Exit code 0 unless a call failed.
 * tests/test_cargo_fmu_targets.py compiles it with mingw-w64 and runs it
 * under wine on the Windows DLL of a `cargo fmu build`. */
#include <stdio.h>
#include <stdlib.h>
#ifdef _WIN32
#include <windows.h>
#define SYM(lib, name) ((void *)GetProcAddress((HMODULE)(lib), name))
#else
#include <dlfcn.h>
#define SYM(lib, name) dlsym(lib, name)
#endif
#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    (void)env; (void)category;
    fprintf(stderr, "%s: status %d: %s\n", name, (int)status, message);
}

static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

#define F(name) fmi2##name##TYPE *name = (fmi2##name##TYPE *)SYM(lib, "fmi2" #name)
#define CHECK(call) do { if ((call) != fmi2OK) { fprintf(stderr, "%s failed\n", #call); return 1; } } while (0)

int main(int argc, char **argv) {
    if (argc != 6) { fprintf(stderr, "usage: msd_cs LIBRARY GUID VR STOP STEP\n"); return 2; }
#ifdef _WIN32
    void *lib = (void *)LoadLibraryA(argv[1]);
#else
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
#endif
    if (!lib) { fprintf(stderr, "cannot load %s\n", argv[1]); return 1; }
    F(Instantiate); F(SetupExperiment); F(EnterInitializationMode); F(ExitInitializationMode);
    F(GetReal); F(DoStep); F(Terminate); F(FreeInstance);
    if (!Instantiate || !SetupExperiment || !EnterInitializationMode || !ExitInitializationMode ||
        !GetReal || !DoStep || !Terminate || !FreeInstance) {
        fprintf(stderr, "a function is missing\n");
        return 1;
    }
    const fmi2ValueReference vr = (fmi2ValueReference)strtoul(argv[3], NULL, 10);
    const double stop = strtod(argv[4], NULL), step = strtod(argv[5], NULL);
    const long n = (long)(stop / step + 0.5);
    fmi2Component c = Instantiate("msd", fmi2CoSimulation, argv[2], "", &callbacks, fmi2False,
                                  fmi2False);
    if (!c) { fprintf(stderr, "fmi2Instantiate failed\n"); return 1; }
    CHECK(SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, stop));
    CHECK(EnterInitializationMode(c));
    CHECK(ExitInitializationMode(c));
    fmi2Real x;
    CHECK(GetReal(c, &vr, 1, &x));
    printf("%a %a\n", 0.0, x);
    for (long k = 0; k < n; k++) {
        CHECK(DoStep(c, k * step, step, fmi2True));
        CHECK(GetReal(c, &vr, 1, &x));
        printf("%a %a\n", (k + 1) * step, x);
    }
    CHECK(Terminate(c));
    FreeInstance(c);
    return 0;
}
