/* C-ABI probes of one FMU binary, as a C master on any platform would call
 * it: `probe LIBRARY GUID`. Each probe prints one line, "ok NAME: ..." when
 * the FMU answered as the standard asks, else "FAIL NAME: ...", with the
 * status and the FMU's first log message; the short run prints its outputs
 * in C99 hex floats (%a), so two platforms' transcripts are equal only if
 * their results are equal bit for bit. Exit code 0 unless a probe failed. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#ifdef _WIN32
#include <windows.h>
#define SYM(lib, name) ((void *)GetProcAddress((HMODULE)(lib), name))
#else
#include <dlfcn.h>
#define SYM(lib, name) dlsym(lib, name)
#endif
#include "fmi2Functions.h"

static char first_message[512];
static int failures;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    (void)env; (void)name; (void)category;
    if (status >= fmi2Warning && first_message[0] == '\0') {
        va_list ap;
        va_start(ap, message);
        vsnprintf(first_message, sizeof first_message, message, ap);
        va_end(ap);
    }
}

static const fmi2CallbackFunctions callbacks = {logger, NULL, NULL, NULL, NULL};

static void report(const char *name, int ok, int status) {
    printf("%s %s: status %d, \"%s\"\n", ok ? "ok" : "FAIL", name, status, first_message);
    if (!ok) failures++;
    first_message[0] = '\0';
}

#define F(name) fmi2##name##TYPE *name = (fmi2##name##TYPE *)SYM(lib, "fmi2" #name)

static fmi2SetupExperimentTYPE *SetupExperiment;
static fmi2EnterInitializationModeTYPE *EnterInitializationMode;
static fmi2ExitInitializationModeTYPE *ExitInitializationMode;

/* Setup (no tolerance, start 0, no stop time) and initialization, defaults kept. */
static fmi2Status initialize(fmi2Component c) {
    fmi2Status s = SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
    s = s == fmi2OK ? EnterInitializationMode(c) : s;
    return s == fmi2OK ? ExitInitializationMode(c) : s;
}

int main(int argc, char **argv) {
    if (argc != 3) { fprintf(stderr, "usage: probe LIBRARY GUID\n"); return 2; }
#ifdef _WIN32
    void *lib = (void *)LoadLibraryA(argv[1]);
#else
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
#endif
    if (!lib) { fprintf(stderr, "probe: cannot load %s\n", argv[1]); return 2; }
    const char *guid = argv[2];
    F(GetVersion); F(GetTypesPlatform); F(Instantiate); F(FreeInstance); F(Terminate); F(DoStep);
    SetupExperiment = (fmi2SetupExperimentTYPE *)SYM(lib, "fmi2SetupExperiment");
    EnterInitializationMode = (fmi2EnterInitializationModeTYPE *)SYM(lib, "fmi2EnterInitializationMode");
    ExitInitializationMode = (fmi2ExitInitializationModeTYPE *)SYM(lib, "fmi2ExitInitializationMode");
    F(GetReal); F(SetReal); F(SerializedFMUstateSize); F(SerializeFMUstate);
    F(DeSerializeFMUstate); F(GetFMUstate); F(FreeFMUstate);
    if (!GetVersion || !Instantiate || !DeSerializeFMUstate) {
        fprintf(stderr, "probe: missing functions\n");
        return 2;
    }
    printf("%s %s\n", GetVersion(), GetTypesPlatform());

    fmi2Component c = Instantiate("probe", fmi2CoSimulation, "{not-the-guid}", "", &callbacks,
                                  fmi2False, fmi2False);
    report("a wrong GUID gives NULL", c == NULL, -1);
    c = Instantiate("probe", fmi2CoSimulation, guid, "", NULL, fmi2False, fmi2False);
    report("no callbacks give NULL", c == NULL, -1);

    c = Instantiate("probe", fmi2CoSimulation, guid, "", &callbacks, fmi2False, fmi2False);
    report("instantiate", c != NULL, -1);
    if (!c) return 1;
    fmi2Status s = DoStep(c, 0.0, 1e-3, fmi2True);
    report("doStep before initialization is refused", s == fmi2Error && first_message[0], s);
    FreeInstance(c);

    c = Instantiate("probe", fmi2CoSimulation, guid, "", &callbacks, fmi2False, fmi2False);
    first_message[0] = '\0'; /* the warning that "" is no resource location */
    s = SetupExperiment(c, fmi2True, NAN, 0.0, fmi2False, 0.0);
    report("a NaN tolerance is refused", s == fmi2Error && first_message[0], s);
    FreeInstance(c);

    c = Instantiate("probe", fmi2CoSimulation, guid, "", &callbacks, fmi2False, fmi2False);
    first_message[0] = '\0'; /* the warning that "" is no resource location */
    fmi2Real x = 1.0;
    s = SetReal(c, NULL, 1, &x);
    report("a NULL value-reference array is refused", s == fmi2Error && first_message[0], s);
    FreeInstance(c);

    c = Instantiate("probe", fmi2CoSimulation, guid, "", &callbacks, fmi2False, fmi2False);
    first_message[0] = '\0'; /* the warning that "" is no resource location */
    fmi2ValueReference bad = 999999;
    s = SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
    s = s == fmi2OK ? EnterInitializationMode(c) : s;
    s = s == fmi2OK ? GetReal(c, &bad, 1, &x) : s;
    report("an unknown value reference is refused", s == fmi2Error && first_message[0], s);
    FreeInstance(c);

    c = Instantiate("probe", fmi2CoSimulation, guid, "", &callbacks, fmi2False, fmi2False);
    first_message[0] = '\0'; /* the warning that "" is no resource location */
    s = initialize(c);
    report("initialization", s == fmi2OK, s);
    s = DoStep(c, 0.0, -1e-3, fmi2True);
    report("a negative step is refused", s == fmi2Error && first_message[0], s);
    FreeInstance(c);

    c = Instantiate("probe", fmi2CoSimulation, guid, "", &callbacks, fmi2False, fmi2False);
    first_message[0] = '\0'; /* the warning that "" is no resource location */
    s = initialize(c);
    s = s == fmi2OK ? DoStep(c, NAN, 1e-3, fmi2True) : s;
    report("a NaN communication point is refused", s == fmi2Error && first_message[0], s);
    FreeInstance(c);

    /* A short run: 200 steps of 1 ms with the defaults, the first Real
     * values printed exactly, and a state saved, serialized and restored. */
    c = Instantiate("probe", fmi2CoSimulation, guid, "", &callbacks, fmi2False, fmi2False);
    first_message[0] = '\0'; /* the warning that "" is no resource location */
    s = initialize(c);
    for (int k = 0; k < 200 && s == fmi2OK; k++) s = DoStep(c, k * 1e-3, 1e-3, fmi2True);
    report("200 steps", s == fmi2OK, s);
    fmi2ValueReference vr[8] = {0, 1, 2, 3, 4, 5, 6, 7};
    fmi2Real v[8];
    for (int k = 0; k < 8; k++) {
        fmi2Status g = GetReal(c, &vr[k], 1, &v[k]);
        if (g == fmi2OK) printf("  vr %d = %a\n", k, v[k]);
        first_message[0] = '\0';
    }
    fmi2FMUstate st = NULL;
    size_t size = 0;
    s = GetFMUstate(c, &st);
    s = s == fmi2OK ? SerializedFMUstateSize(c, st, &size) : s;
    static char blob[1 << 20];
    s = s == fmi2OK && size <= sizeof blob ? SerializeFMUstate(c, st, blob, size) : s;
    report("a state is serialized", s == fmi2OK && size > 0, s);
    fmi2FMUstate back = NULL;
    blob[size / 2] ^= 0x5a;
    s = DeSerializeFMUstate(c, blob, size, &back);
    report("a damaged state is refused", s == fmi2Error && first_message[0], s);
    FreeFMUstate(c, &st);
    Terminate(c);
    FreeInstance(c);
    return failures ? 1 : 0;
}
