/*
 * A small FMI 2.0 Co-Simulation FMU for the importer tests ("Stub"), compiled at test time.
 *
 * Model: one state x with dx/dt = k * u (explicit Euler per communication step, which is exact
 * for inputs held over the step: x(t + h) = x(t) + k * u * h).
 *
 * Behaviour switches (parameter `mode`, an enumeration): 1 normal; 2 pending (fmi2DoStep returns
 * fmi2Pending and fmi2GetStatus reports fmi2Pending for 3 polls, then fmi2OK); 3 discard (a step
 * ending after t = 0.5 is discarded); 4 hang (the step stays pending until fmi2CancelStep).
 * A non-positive step size is an fmi2Error with a log message. `log_width` > 0 makes every step
 * log a message of that many characters.
 *
 * Every exported function can be left out with -DOMIT_<name> (for the missing-symbol tests),
 * and -DSTUB_VERSION='"x"' changes what fmi2GetVersion returns.
 * -DSTUB_CONSTRUCTOR_FILE='"/path"' adds a library constructor that writes that file (to show
 * that a tool which must not run the FMU's code does not load the library), and
 * -DSTUB_CONSTRUCTOR_CRASH one that raises SIGSEGV (in whatever process loads the library).
 * -DSTUB_HUGE_STATE_SIZE makes fmi2SerializedFMUstateSize report SIZE_MAX bytes.
 * Misbehaviour after a sound start: -DSTUB_X_OUTPUT='expr' makes fmi2GetReal report expr
 * (of s and x) as x, -DSTUB_GETREAL_NO_WRITE makes it return fmi2OK without writing,
 * -DSTUB_TERMINATE_ERROR makes fmi2Terminate fail, -DSTUB_EXIT_IN_DOSTEP=T calls exit(0) in
 * the first fmi2DoStep that ends after t = T (-DSTUB_UNDERSCORE_EXIT_IN_DOSTEP=T: _exit(0),
 * which runs no at-exit hook), -DSTUB_CRASH_IN_DOSTEP=T writes through a NULL
 * pointer there instead (SIGSEGV), -DSTUB_HANG_IN_DOSTEP=T never returns from it (it waits
 * for a signal), -DSTUB_FREE_ABORT aborts in fmi2FreeInstance. -DSTUB_FROM_RUN=N makes the
 * three DoStep switches act only from the N-th run on (a run starts with each fmi2DoStep from
 * the start time of fmi2SetupExperiment, e.g. each trial of an ILC experiment; default 1), and
 * -DSTUB_FROM_INSTANCE=N only in the N-th instance the library creates and later ones (a count
 * of the process, e.g. the model instance of norm-optimal ILC's second linearisation; default
 * 1), and -DSTUB_ONLY_IF_DQ2_0=V only in an instance whose arm parameter dq2_0 is V (one set of a sweep).
 *
 * A two-joint "arm" (Real value references 10-19, the TwoLinkArm contract that `cosim ilc`
 * drives): inputs tau1, tau2 (10, 11), outputs q1, q2 (12, 13) and dq1, dq2 (14, 15),
 * parameters q1_0, q2_0, dq1_0, dq2_0 (16-19) setting the initial state; q'' = tau, explicit
 * Euler per communication step. The enumeration `mode` doubles as its `friction_model`.
 */
#include <limits.h>
#include <signal.h>
#include <stdlib.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum {
    fmi2DoStepStatus,
    fmi2PendingStatus,
    fmi2LastSuccessfulTime,
    fmi2Terminated
} fmi2StatusKind;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String,
                                   fmi2String, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void *);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);
typedef struct {
    const fmi2CallbackLogger logger;
    const fmi2CallbackAllocateMemory allocateMemory;
    const fmi2CallbackFreeMemory freeMemory;
    const fmi2StepFinished stepFinished;
    const fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#define STUB_GUID "{8c4e810f-3df3-4a00-8276-176fa3c9f000}"
#ifndef STUB_VERSION
#define STUB_VERSION "2.0"
#endif
#define EXPORT __attribute__((visibility("default")))

/* The part of the instance that an FMU state saves and restores. */
typedef struct {
    double time, x, u, k;
    int mode, log_width, flag;
    char label[64];
    int pending_polls;
    double tau[2], q[2], dq[2], q0[2], dq0[2];
} StubData;

typedef struct {
    const fmi2CallbackFunctions *cb;
    char name[64];
    int logging_on;
    int live_states;
    double start;
    int runs; /* fmi2DoStep calls from `start`: not part of the FMU state, never reset */
    int ordinal; /* 1 for the first instance the library created in this process, ... */
    StubData data;
} Stub;

#define LOG(s, status, category, ...)                                                    \
    do {                                                                                 \
        if ((s)->cb->logger)                                                             \
            (s)->cb->logger((s)->cb->componentEnvironment, (s)->name, status, category, \
                            __VA_ARGS__);                                                \
    } while (0)

static void initial_data(StubData *d) {
    memset(d, 0, sizeof *d);
    d->k = 1.0;
    d->mode = 1;
    strcpy(d->label, "stub");
}

#ifdef STUB_CONSTRUCTOR_CRASH
__attribute__((constructor)) static void stub_constructor_crash(void) {
    /* The default action, whatever handler the loading process installed (Rust's returns
     * from a SIGSEGV that is not a stack overflow). */
    signal(SIGSEGV, SIG_DFL);
    raise(SIGSEGV);
}
#endif

#ifdef STUB_CONSTRUCTOR_FILE
__attribute__((constructor)) static void stub_constructor(void) {
    FILE *f = fopen(STUB_CONSTRUCTOR_FILE, "w");
    if (f) {
        fputs("the Stub library's constructor ran\n", f);
        fclose(f);
    }
}
#endif

#ifndef OMIT_fmi2GetTypesPlatform
EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
#endif
#ifndef OMIT_fmi2GetVersion
EXPORT const char *fmi2GetVersion(void) { return STUB_VERSION; }
#endif
#ifndef OMIT_fmi2SetDebugLogging
EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n,
                                      const fmi2String categories[]) {
    Stub *s = c;
    s->logging_on = on;
    LOG(s, fmi2OK, "logEvents", "debug logging %s for %zu categories%s%s", on ? "on" : "off", n,
        n > 0 ? ", first " : "", n > 0 ? categories[0] : "");
    return fmi2OK;
}
#endif
#ifndef OMIT_fmi2Instantiate
EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                                     fmi2String resources, const fmi2CallbackFunctions *cb,
                                     fmi2Boolean visible, fmi2Boolean logging_on) {
    (void)visible;
    if (cb == NULL || cb->allocateMemory == NULL) return NULL;
    if (type != fmi2CoSimulation) {
        cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError",
                   "Stub supports Co-Simulation only");
        return NULL;
    }
    if (guid == NULL || strcmp(guid, STUB_GUID) != 0) {
        cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError",
                   "wrong GUID %s, expected %s", guid ? guid : "(null)", STUB_GUID);
        return NULL;
    }
    static int instances = 0;
    Stub *s = cb->allocateMemory(1, sizeof(Stub));
    if (s == NULL) return NULL;
    s->ordinal = ++instances;
    s->cb = cb;
    snprintf(s->name, sizeof s->name, "%s", name);
    s->logging_on = logging_on;
    s->start = 0;
    s->runs = 0;
    initial_data(&s->data);
    LOG(s, fmi2OK, "logEvents", "instantiated '%s' (resources %s), %d of %d", name, resources, 1,
        1);
    return s;
}
#endif
#ifndef OMIT_fmi2FreeInstance
EXPORT void fmi2FreeInstance(fmi2Component c) {
    Stub *s = c;
#ifdef STUB_FREE_ABORT
    abort();
#endif
    if (s) s->cb->freeMemory(s);
}
#endif
#ifndef OMIT_fmi2SetupExperiment
EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol,
                                      fmi2Real start, fmi2Boolean stop_defined, fmi2Real stop) {
    (void)tol_defined, (void)tol, (void)stop_defined, (void)stop;
    ((Stub *)c)->data.time = start;
    ((Stub *)c)->start = start;
    return fmi2OK;
}
#endif
#ifndef OMIT_fmi2EnterInitializationMode
EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
#endif
#ifndef OMIT_fmi2ExitInitializationMode
EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
#endif
#ifndef OMIT_fmi2Terminate
EXPORT fmi2Status fmi2Terminate(fmi2Component c) {
#ifdef STUB_TERMINATE_ERROR
    LOG((Stub *)c, fmi2Error, "logStatusError", "terminate fails on purpose");
    return fmi2Error;
#else
    (void)c;
    return fmi2OK;
#endif
}
#endif
#ifndef OMIT_fmi2Reset
EXPORT fmi2Status fmi2Reset(fmi2Component c) {
    initial_data(&((Stub *)c)->data);
    return fmi2OK;
}
#endif

static fmi2Status unknown_reference(Stub *s, const char *type, fmi2ValueReference vr) {
    LOG(s, fmi2Error, "logStatusError", "unknown %s value reference %u", type, vr);
    return fmi2Error;
}

#ifndef OMIT_fmi2GetReal
EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                              fmi2Real value[]) {
    Stub *s = c;
#ifdef STUB_GETREAL_NO_WRITE
    (void)vr, (void)n, (void)value, (void)s;
    return fmi2OK;
#endif
#ifndef STUB_X_OUTPUT
#define STUB_X_OUTPUT x
#endif
    for (size_t i = 0; i < n; i++) {
        double x = s->data.x;
        switch (vr[i]) {
        case 0: value[i] = STUB_X_OUTPUT; break;
        case 1: value[i] = s->data.u; break;
        case 2: value[i] = s->data.k; break;
        case 10: case 11: value[i] = s->data.tau[vr[i] - 10]; break;
        case 12: case 13: value[i] = s->data.q[vr[i] - 12]; break;
        case 14: case 15: value[i] = s->data.dq[vr[i] - 14]; break;
        case 16: case 17: value[i] = s->data.q0[vr[i] - 16]; break;
        case 18: case 19: value[i] = s->data.dq0[vr[i] - 18]; break;
        default: return unknown_reference(s, "Real", vr[i]);
        }
    }
    return fmi2OK;
}
#endif
#ifndef OMIT_fmi2GetInteger
EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 fmi2Integer value[]) {
    Stub *s = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case 0: value[i] = s->data.mode; break;
        case 1: value[i] = s->data.log_width; break;
        case 2: value[i] = s->live_states; break;
        default: return unknown_reference(s, "Integer", vr[i]);
        }
    }
    return fmi2OK;
}
#endif
#ifndef OMIT_fmi2GetBoolean
EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 fmi2Boolean value[]) {
    Stub *s = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != 0) return unknown_reference(s, "Boolean", vr[i]);
        value[i] = s->data.flag;
    }
    return fmi2OK;
}
#endif
#ifndef OMIT_fmi2GetString
EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                fmi2String value[]) {
    Stub *s = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != 0) return unknown_reference(s, "String", vr[i]);
        value[i] = s->data.label;
    }
    return fmi2OK;
}
#endif
#ifndef OMIT_fmi2SetReal
EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                              const fmi2Real value[]) {
    Stub *s = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case 0: s->data.x = value[i]; break;
        case 1: s->data.u = value[i]; break;
        case 2: s->data.k = value[i]; break;
        case 10: case 11: s->data.tau[vr[i] - 10] = value[i]; break;
        case 16: case 17: s->data.q0[vr[i] - 16] = s->data.q[vr[i] - 16] = value[i]; break;
        case 18: case 19: s->data.dq0[vr[i] - 18] = s->data.dq[vr[i] - 18] = value[i]; break;
        default: return unknown_reference(s, "Real", vr[i]);
        }
    }
    return fmi2OK;
}
#endif
#ifndef OMIT_fmi2SetInteger
EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 const fmi2Integer value[]) {
    Stub *s = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case 0: s->data.mode = value[i]; break;
        case 1: s->data.log_width = value[i]; break;
        default: return unknown_reference(s, "Integer", vr[i]);
        }
    }
    return fmi2OK;
}
#endif
#ifndef OMIT_fmi2SetBoolean
EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 const fmi2Boolean value[]) {
    Stub *s = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != 0) return unknown_reference(s, "Boolean", vr[i]);
        s->data.flag = value[i];
    }
    return fmi2OK;
}
#endif
#ifndef OMIT_fmi2SetString
EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                const fmi2String value[]) {
    Stub *s = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != 0) return unknown_reference(s, "String", vr[i]);
        snprintf(s->data.label, sizeof s->data.label, "%s", value[i]);
    }
    return fmi2OK;
}
#endif
#ifndef OMIT_fmi2GetFMUstate
EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    Stub *s = c;
    if (*state == NULL) {
        *state = s->cb->allocateMemory(1, sizeof(StubData));
        if (*state == NULL) return fmi2Error;
        s->live_states++;
    }
    memcpy(*state, &s->data, sizeof(StubData));
    return fmi2OK;
}
#endif
#ifndef OMIT_fmi2SetFMUstate
EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    Stub *s = c;
    if (state == NULL) return fmi2Error;
    memcpy(&s->data, state, sizeof(StubData));
    return fmi2OK;
}
#endif
#ifndef OMIT_fmi2FreeFMUstate
EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    Stub *s = c;
    if (state == NULL || *state == NULL) return fmi2OK;
    s->cb->freeMemory(*state);
    *state = NULL;
    s->live_states--;
    return fmi2OK;
}
#endif

#define STATE_MAGIC "STUBSTAT"

#ifndef OMIT_fmi2SerializedFMUstateSize
EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    (void)c, (void)state;
#ifdef STUB_HUGE_STATE_SIZE
    *size = (size_t)-1;
#else
    *size = 8 + sizeof(StubData);
#endif
    return fmi2OK;
}
#endif
#ifndef OMIT_fmi2SerializeFMUstate
EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[],
                                        size_t size) {
    Stub *s = c;
    if (size != 8 + sizeof(StubData)) {
        LOG(s, fmi2Error, "logStatusError", "serialize: buffer of %zu bytes, need %zu", size,
            8 + sizeof(StubData));
        return fmi2Error;
    }
    memcpy(bytes, STATE_MAGIC, 8);
    memcpy(bytes + 8, state, sizeof(StubData));
    return fmi2OK;
}
#endif
#ifndef OMIT_fmi2DeSerializeFMUstate
EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size,
                                          fmi2FMUstate *state) {
    Stub *s = c;
    if (size != 8 + sizeof(StubData) || memcmp(bytes, STATE_MAGIC, 8) != 0) {
        LOG(s, fmi2Error, "logStatusError",
            "serialized state of %zu bytes is not a Stub state (expected %zu bytes starting %s)",
            size, 8 + sizeof(StubData), STATE_MAGIC);
        return fmi2Error;
    }
    if (*state == NULL) {
        *state = s->cb->allocateMemory(1, sizeof(StubData));
        if (*state == NULL) return fmi2Error;
        s->live_states++;
    }
    memcpy(*state, bytes + 8, sizeof(StubData));
    return fmi2OK;
}
#endif
#ifndef OMIT_fmi2GetDirectionalDerivative
EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[],
                                               size_t nu, const fmi2ValueReference k[], size_t nk,
                                               const fmi2Real dk[], fmi2Real du[]) {
    (void)u, (void)nu, (void)k, (void)nk, (void)dk, (void)du;
    LOG((Stub *)c, fmi2Error, "logStatusError", "fmi2GetDirectionalDerivative is not supported");
    return fmi2Error;
}
#endif
#ifndef OMIT_fmi2SetRealInputDerivatives
EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                              size_t n, const fmi2Integer order[],
                                              const fmi2Real value[]) {
    (void)vr, (void)n, (void)order, (void)value;
    LOG((Stub *)c, fmi2Error, "logStatusError", "fmi2SetRealInputDerivatives is not supported");
    return fmi2Error;
}
#endif
#ifndef OMIT_fmi2GetRealOutputDerivatives
EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                               size_t n, const fmi2Integer order[],
                                               fmi2Real value[]) {
    (void)vr, (void)n, (void)order, (void)value;
    LOG((Stub *)c, fmi2Error, "logStatusError", "fmi2GetRealOutputDerivatives is not supported");
    return fmi2Error;
}
#endif
#ifndef OMIT_fmi2DoStep
EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_set_prior) {
    Stub *s = c;
    (void)no_set_prior;
    if (!(h > 0)) {
        LOG(s, fmi2Error, "logStatusError", "non-positive step size %g at t = %g", h, t);
        return fmi2Error;
    }
    if (s->data.mode == 3 && t + h > 0.5 + 1e-12) {
        LOG(s, fmi2Discard, "logStatusDiscard", "step from t = %g to %g rejected (limit 0.5)", t,
            t + h);
        return fmi2Discard;
    }
    if (s->data.log_width > 0)
        LOG(s, fmi2OK, "logEvents", "%0*d", s->data.log_width, 7);
#ifndef STUB_FROM_RUN
#define STUB_FROM_RUN 1
#endif
    if (t == s->start) s->runs++;
#ifndef STUB_FROM_INSTANCE
#define STUB_FROM_INSTANCE 1
#endif
    int misbehave = s->runs >= STUB_FROM_RUN && s->ordinal >= STUB_FROM_INSTANCE;
#ifdef STUB_ONLY_IF_DQ2_0
    misbehave = misbehave && s->data.dq0[1] == STUB_ONLY_IF_DQ2_0;
#endif
    (void)misbehave;
#ifdef STUB_EXIT_IN_DOSTEP
    if (misbehave && t + h > STUB_EXIT_IN_DOSTEP) exit(0);
#endif
#ifdef STUB_UNDERSCORE_EXIT_IN_DOSTEP
    if (misbehave && t + h > STUB_UNDERSCORE_EXIT_IN_DOSTEP) _exit(0);
#endif
#ifdef STUB_CRASH_IN_DOSTEP
    if (misbehave && t + h > STUB_CRASH_IN_DOSTEP)
        *(volatile int *)(size_t)(s->data.mode * 0) = 1;
#endif
#ifdef STUB_HANG_IN_DOSTEP
    if (misbehave && t + h > STUB_HANG_IN_DOSTEP)
        for (;;) pause();
#endif
    s->data.x += s->data.k * s->data.u * h;
    for (int j = 0; j < 2; j++) {
        s->data.q[j] += s->data.dq[j] * h;
        s->data.dq[j] += s->data.tau[j] * h;
    }
    s->data.time = t + h;
    if (s->data.mode == 2 || s->data.mode == 4) {
        s->data.pending_polls = s->data.mode == 2 ? 3 : INT_MAX;
        LOG(s, fmi2Pending, "logEvents", "step to %g runs asynchronously", t + h);
        LOG(s, (fmi2Status)42, "logEvents", "a status code outside FMI 2.0");
        return fmi2Pending;
    }
    return fmi2OK;
}
#endif
#ifndef OMIT_fmi2CancelStep
EXPORT fmi2Status fmi2CancelStep(fmi2Component c) {
    Stub *s = c;
    s->data.pending_polls = 0;
    LOG(s, fmi2OK, "logEvents", "step cancelled");
    return fmi2OK;
}
#endif
#ifndef OMIT_fmi2GetStatus
EXPORT fmi2Status fmi2GetStatus(fmi2Component c, fmi2StatusKind kind, fmi2Status *value) {
    Stub *s = c;
    if (kind != fmi2DoStepStatus) return fmi2Error;
    if (s->data.pending_polls > 0) {
        s->data.pending_polls--;
        *value = fmi2Pending;
    } else {
        *value = fmi2OK;
    }
    return fmi2OK;
}
#endif
#ifndef OMIT_fmi2GetRealStatus
EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, fmi2StatusKind kind, fmi2Real *value) {
    if (kind != fmi2LastSuccessfulTime) return fmi2Error;
    *value = ((Stub *)c)->data.time;
    return fmi2OK;
}
#endif
#ifndef OMIT_fmi2GetIntegerStatus
EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, fmi2StatusKind kind, fmi2Integer *value) {
    (void)c, (void)kind, (void)value;
    return fmi2Error;
}
#endif
#ifndef OMIT_fmi2GetBooleanStatus
EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, fmi2StatusKind kind, fmi2Boolean *value) {
    if (kind != fmi2Terminated) return fmi2Error;
    *value = ((Stub *)c)->data.mode == 3;
    return fmi2OK;
}
#endif
#ifndef OMIT_fmi2GetStringStatus
EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, fmi2StatusKind kind, fmi2String *value) {
    if (kind != fmi2PendingStatus) return fmi2Error;
    *value = ((Stub *)c)->data.pending_polls > 0 ? "computing" : "idle";
    return fmi2OK;
}
#endif
